// The shape of a ros2_control-style hardware interface around the xjoint C ABI:
// on_init() builds everything (allocates), read() / update() / write() run in the
// real-time loop (no allocation, no lock: only "Real-time: yes" calls). It does
// not build against ROS 2 (not installable here): the class has the same
// methods, and main() drives it at 1 kHz against the C plant standing in for
// the robot's drivers, so `make test-c` compiles and runs it (ASan + UBSan).
//
// On an error status in the loop: keep the last safe tensions (the controller's
// output is not written on an error) and report; after a few in a row, stop
// (hold the motors at the last tensions or bring the robot to its safe state).
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "xjoint.h"

namespace {

constexpr size_t kJoints = 4, kCables = 3, kRef = 2;

class XjointHardware {
  public:
    // on_init / on_configure: not real-time.
    bool on_init(const char *controller_toml) {
        if (xj_robot_from_preset("4j3c-force", &robot_) != XJ_OK) return fail("robot");
        if (xj_controller_from_toml(robot_, controller_toml, &ctrl_) != XJ_OK) return fail("controller");
        XjControllerSizes s{};
        if (xj_controller_sizes(ctrl_, &s) != XJ_OK || s.n_joints != kJoints || s.n_cables != kCables || s.n_reference != kRef)
            return fail("sizes");
        XjSensorOptions so{};
        xj_sensor_options_default(&so);
        so.joints = XJ_JOINTS_ENCODERS;
        so.joint_resolution = 2.0 * M_PI / 524288.0;
        so.velocity_filter_hz = 30.0;
        so.force_filter_hz = 30.0;
        if (xj_sensors_new(robot_, &so, period_, &sensors_) != XJ_OK) return fail("sensors");
        // the "hardware": the C plant at the equilibrium x = -0.19, y = 0.34
        XjPlantOptions po{};
        xj_plant_options_default(&po);
        po.f_max = 92.3;
        if (xj_plant_new(robot_, &po, &plant_) != XJ_OK) return fail("plant");
        XjTarget t[2] = {{XJ_TARGET_X, 0, -0.19}, {XJ_TARGET_Y, 0, 0.34}};
        uint32_t min_cable = 0;
        double residual = 0.0;
        if (xj_robot_equilibrium(robot_, t, 2, 10.0, nullptr, 0, nullptr, 0, alpha_.data(), kJoints, tensions_.data(), kCables,
                                 &min_cable, &residual) != XJ_OK)
            return fail("equilibrium");
        if (xj_plant_set_rest(plant_, alpha_.data(), kJoints) != XJ_OK) return fail("rest");
        safe_ = tensions_;
        return true;
    }

    // read(): the sensors (here: the plant's encoders through the sensor chain).
    bool read() {
        return xj_sensors_measure(sensors_, plant_, safe_.data(), kCables, alpha_.data(), kJoints, alpha_dot_.data(), kJoints,
                                  force_.data(), 2) == XJ_OK;
    }

    // update(): the control law, at the reference of time t.
    bool update(double t) {
        const double s = 0.5 - 0.5 * std::cos(M_PI * std::fmin(t, 1.0));  // 1 s, smooth
        const double sd = t < 1.0 ? 0.5 * M_PI * std::sin(M_PI * t) : 0.0;
        const double sdd = t < 1.0 ? 0.5 * M_PI * M_PI * std::cos(M_PI * t) : 0.0;
        const std::array<double, kRef> q{-0.19 - 0.02 * s, 0.34}, qd{-0.02 * sd, 0.0}, qdd{-0.02 * sdd, 0.0};
        const int status = xj_controller_step(ctrl_, alpha_.data(), kJoints, alpha_dot_.data(), kJoints, force_.data(), 2, q.data(),
                                              qd.data(), qdd.data(), kRef, nullptr, 0, period_, tensions_.data(), kCables);
        if (status != XJ_OK) {
            ++errors_in_a_row_;  // keep safe_ (the last good tensions)
            return errors_in_a_row_ < 5;
        }
        errors_in_a_row_ = 0;
        safe_ = tensions_;
        return true;
    }

    // write(): the motor commands (here: the plant, advanced by one period).
    bool write() {
        return xj_plant_set_commands(plant_, safe_.data(), kCables, nullptr) == XJ_OK &&
               xj_plant_step(plant_, period_ / 10.0, 10) == XJ_OK;
    }

    double x() {
        std::array<double, kJoints> a{}, ad{};
        std::array<double, 3> ee{};
        std::array<double, 2> f{};
        xj_plant_observe(plant_, a.data(), kJoints, ad.data(), kJoints, ee.data(), 3, f.data(), 2);
        return ee[0];
    }

    ~XjointHardware() {
        xj_plant_free(plant_);
        xj_sensors_free(sensors_);
        xj_controller_free(ctrl_);
        xj_robot_free(robot_);
    }

  private:
    static bool fail(const char *what) {
        char msg[512];
        xj_last_error(msg, sizeof msg);
        std::fprintf(stderr, "on_init: %s: %s\n", what, msg);
        return false;
    }

    const double period_ = 1e-3;
    XjRobot *robot_ = nullptr;
    XjController *ctrl_ = nullptr;
    XjSensors *sensors_ = nullptr;
    XjPlant *plant_ = nullptr;
    std::array<double, kJoints> alpha_{}, alpha_dot_{};
    std::array<double, 2> force_{};
    std::array<double, kCables> tensions_{}, safe_{};
    int errors_in_a_row_ = 0;
};

}  // namespace

int main() {
    XjointHardware hw;
    if (!hw.on_init("kind = \"pctc\"\nomega = 12.0\nf_min = 10.0\nf_max = 92.3")) return 1;
    for (int k = 0; k < 2000; ++k) {  // the controller manager's loop, 2 s at 1 kHz
        if (!hw.read() || !hw.update(k * 1e-3) || !hw.write()) {
            std::fprintf(stderr, "loop stopped at cycle %d\n", k);
            return 1;
        }
    }
    const double x = hw.x();
    std::printf("ros2_control skeleton: 2000 cycles, x = %.4f m (reference -0.2100 m)\n", x);
    return std::fabs(x + 0.21) < 2e-3 ? 0 : 1;
}
