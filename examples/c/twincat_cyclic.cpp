// The shape of a TwinCAT-style cyclic task (an ITcCyclic::CycleUpdate of a C++
// module, called by the PLC's real-time task every 1 ms) around the xjoint C ABI.
// It does not build against TwinCAT (not installable here): the module keeps
// the same split — SetObjStateIP (init: builds the handles, allocates) and
// CycleUpdate (real-time: only "Real-time: yes" calls, fixed-size buffers in the
// module) — and main() plays the task against the C plant, 12 s of seed 000
// Fig. 11 (contact supervisor on the wall), so `make test-c` compiles and runs it.
#include <cmath>
#include <cstdio>

#include "xjoint.h"

namespace {

// What the process image would hold: inputs mapped from the EtherCAT drives and
// sensors, outputs to the motor drives.
struct ProcessImage {
    double alpha[4], alpha_dot[4], force[2];  // inputs (here: written by the sensor chain)
    double tensions[3];                       // outputs [N]
    int status;                               // last ABI status, for the PLC
};

class CyclicModule {
  public:
    // SetObjStateIP (init -> op): not real-time.
    bool init() {
        if (xj_robot_from_preset("4j3c-force", &robot_) != XJ_OK) return false;
        const char *table =
            "kind = \"contact-supervisor\"\nforce_outputs = \"x\"\nomega = 12.0\nkp_force = 0.1\nki_force = 10.0\n"
            "f_desired = [3.0]\nf_min = 10.0\nf_max = 92.3";
        if (xj_controller_from_toml(robot_, table, &ctrl_) != XJ_OK) return false;
        const double start[2] = {-0.19, 0.34}, wall[2] = {-0.23, 0.34};
        if (xj_trajectory_new(start, 2, &path_) != XJ_OK) return false;
        if (xj_trajectory_move_to(path_, wall, 2, 1.0, XJ_CYCLOIDAL) != XJ_OK) return false;
        if (xj_trajectory_pause(path_, 2.0) != XJ_OK) return false;
        if (xj_trajectory_move_to(path_, start, 2, 1.0, XJ_CYCLOIDAL) != XJ_OK) return false;
        XjSensorOptions so;
        xj_sensor_options_default(&so);
        so.joints = XJ_JOINTS_ENCODERS;
        so.joint_resolution = 2.0 * M_PI / 524288.0;
        so.velocity_filter_hz = 30.0;
        so.force_filter_hz = 30.0;
        if (xj_sensors_new(robot_, &so, 1e-3, &sensors_) != XJ_OK) return false;
        XjPlantOptions po;
        xj_plant_options_default(&po);
        po.f_max = 92.3;
        if (xj_plant_new(robot_, &po, &plant_) != XJ_OK) return false;
        XjWall w = {-0.22, 1.0, 1e5, 200.0, 0.1};
        if (xj_plant_set_wall(plant_, &w) != XJ_OK) return false;
        XjTarget t[2] = {{XJ_TARGET_X, 0, -0.19}, {XJ_TARGET_Y, 0, 0.34}};
        double a0[4], f0[3], res;
        uint32_t mc;
        if (xj_robot_equilibrium(robot_, t, 2, 10.0, nullptr, 0, nullptr, 0, a0, 4, f0, 3, &mc, &res) != XJ_OK) return false;
        for (int j = 0; j < 3; ++j) image_.tensions[j] = f0[j];
        return xj_plant_set_rest(plant_, a0, 4) == XJ_OK;
    }

    // CycleUpdate: real-time, every 1 ms.
    void cycle_update() {
        const double t = static_cast<double>(cycle_) * 1e-3;
        double q[2], qd[2], qdd[2];
        xj_trajectory_eval(path_, t, q, qd, qdd, 2);
        // inputs (on the robot: the process image, then the sensor chain's filters)
        image_.status = xj_sensors_measure(sensors_, plant_, image_.tensions, 3, image_.alpha, 4, image_.alpha_dot, 4, image_.force, 2);
        if (image_.status == XJ_OK)
            image_.status = xj_controller_step(ctrl_, image_.alpha, 4, image_.alpha_dot, 4, image_.force, 2, q, qd, qdd, 2, nullptr, 0,
                                               1e-3, image_.tensions, 3);
        // on an error image_.tensions keeps the last safe values; the PLC sees image_.status
        XjDiagnostics d;
        if (image_.status == XJ_OK && xj_controller_diagnostics(ctrl_, &d, nullptr, 0, nullptr, 0, nullptr, 0) == XJ_OK)
            contact_cycles_ += d.in_contact;
        // outputs (on the robot: the drives; here the plant)
        xj_plant_set_commands(plant_, image_.tensions, 3, nullptr);
        xj_plant_step(plant_, 1e-4, 10);
        ++cycle_;
    }

    int status() const { return image_.status; }
    long contact_cycles() const { return contact_cycles_; }

    ~CyclicModule() {
        xj_plant_free(plant_);
        xj_sensors_free(sensors_);
        xj_trajectory_free(path_);
        xj_controller_free(ctrl_);
        xj_robot_free(robot_);
    }

  private:
    XjRobot *robot_ = nullptr;
    XjController *ctrl_ = nullptr;
    XjTrajectory *path_ = nullptr;
    XjSensors *sensors_ = nullptr;
    XjPlant *plant_ = nullptr;
    ProcessImage image_{};
    long cycle_ = 0, contact_cycles_ = 0;
};

}  // namespace

int main() {
    CyclicModule module;
    if (!module.init()) {
        char msg[512];
        xj_last_error(msg, sizeof msg);
        std::fprintf(stderr, "init: %s\n", msg);
        return 1;
    }
    for (int k = 0; k < 4500; ++k) {
        module.cycle_update();
        if (module.status() != XJ_OK) {
            std::fprintf(stderr, "cycle %d: status %d\n", k, module.status());
            return 1;
        }
    }
    std::printf("TwinCAT-style cyclic task: 4500 cycles, %ld in contact with the wall\n", module.contact_cycles());
    return module.contact_cycles() > 1000 ? 0 : 1;
}
