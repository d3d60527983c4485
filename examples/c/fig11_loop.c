/* Seed 000 §V-B, Fig. 11 through the C ABI: the 4J3C robot with its force
 * sensor, the contact supervisor (PCTC to the wall, PHFMC at 3 N moving along
 * it, PCTC to leave), a 1 kHz loop against the C plant with a wall at x = -0.22 m,
 * 19-bit joint encoders, 30 Hz Butterworth filters on the velocities and the force.
 * The same settings as examples/seed000-fig11-phfmc-wall.toml.
 *
 *   fig11_loop [log.csv]   runs 12 s, checks the run, writes the log if asked
 *
 * The log has one row per control period with the values at full precision
 * (%.17g): t, alpha_1..4, x, y, gamma, f_1..3 (motor tensions), f_ext_x,
 * f_ext_y (the true force), f_meas_x, f_meas_y, in_contact.
 * Exit status 0 when every check passes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "xjoint.h"

#define N 4
#define NC 3
#define M 2

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAIL: %s\n", what);
        failures++;
    }
}

/* Stops on an error status, with the thread's last error message. */
static void must(int status, const char *call) {
    if (status != XJ_OK) {
        char msg[512];
        xj_last_error(msg, sizeof msg);
        fprintf(stderr, "%s: status %d: %s\n", call, status, msg);
        exit(2);
    }
}

static const char *CONTROLLER =
    "kind = \"contact-supervisor\"\n"
    "outputs = \"xy\"\n"
    "force_outputs = \"x\"\n"
    "omega = 12.0\n"
    "kp_force = 0.1\n"
    "ki_force = 10.0\n"
    "f_desired = [3.0]\n"
    "f_min = 10.0\n"
    "f_max = 92.3\n";

int main(int argc, char **argv) {
    XjRobot *robot = NULL;
    must(xj_robot_from_preset("4j3c-force", &robot), "xj_robot_from_preset");
    size_t n, nc, no;
    must(xj_robot_sizes(robot, &n, &nc, &no), "xj_robot_sizes");
    check(n == N && nc == NC && no == 3, "sizes of 4j3c-force");

    /* start: the equilibrium with minimum tension at x = -0.19, y = 0.34 */
    XjTarget targets[2] = {{XJ_TARGET_X, 0, -0.19}, {XJ_TARGET_Y, 0, 0.34}};
    double alpha0[N], f0[NC], residual;
    uint32_t min_cable;
    must(xj_robot_equilibrium(robot, targets, 2, 10.0, NULL, 0, NULL, 0, alpha0, N, f0, NC, &min_cable, &residual),
         "xj_robot_equilibrium");
    check(residual < 1e-8 && fabs(f0[min_cable] - 10.0) < 1e-9, "equilibrium: one cable at f_min, no residual");
    double zeros[N] = {0};
    double ee0[3];
    must(xj_robot_evaluate(robot, alpha0, N, zeros, N), "xj_robot_evaluate");
    must(xj_robot_end_effector(robot, ee0, 3), "xj_robot_end_effector");
    check(fabs(ee0[0] + 0.19) < 1e-9 && fabs(ee0[1] - 0.34) < 1e-9, "the start pose is at the target");

    XjController *ctrl = NULL;
    must(xj_controller_from_toml(robot, CONTROLLER, &ctrl), "xj_controller_from_toml");
    XjControllerSizes cs;
    must(xj_controller_sizes(ctrl, &cs), "xj_controller_sizes");
    check(cs.n_reference == M && cs.n_force == 1 && cs.n_cables == NC, "controller sizes");
    int32_t kind;
    must(xj_controller_kind(ctrl, &kind), "xj_controller_kind");
    check(kind == XJ_CONTACT_SUPERVISOR, "controller kind");

    /* the path: to the wall, down and up along it, away */
    XjTrajectory *tr = NULL;
    must(xj_trajectory_new(ee0, M, &tr), "xj_trajectory_new");
    const double p1[M] = {-0.23, 0.34}, p2[M] = {-0.23, 0.29}, p3[M] = {-0.23, 0.34}, p4[M] = {-0.19, 0.34};
    must(xj_trajectory_move_to(tr, p1, M, 1.0, XJ_CYCLOIDAL), "move");
    must(xj_trajectory_pause(tr, 1.0), "pause");
    must(xj_trajectory_move_to(tr, p2, M, 3.0, XJ_CYCLOIDAL), "move");
    must(xj_trajectory_pause(tr, 1.0), "pause");
    must(xj_trajectory_move_to(tr, p3, M, 3.0, XJ_CYCLOIDAL), "move");
    must(xj_trajectory_pause(tr, 1.0), "pause");
    must(xj_trajectory_move_to(tr, p4, M, 1.0, XJ_CYCLOIDAL), "move");

    XjSensorOptions so;
    must(xj_sensor_options_default(&so), "xj_sensor_options_default");
    so.joints = XJ_JOINTS_ENCODERS;
    so.joint_resolution = 2.0 * M_PI / 524288.0; /* 19 bits */
    so.velocity_filter_hz = 30.0;
    so.force_noise = 0.05;
    so.force_filter_hz = 30.0;
    so.seed = 11;
    const double period = 1e-3;
    XjSensors *sensors = NULL;
    must(xj_sensors_new(robot, &so, period, &sensors), "xj_sensors_new");

    XjPlantOptions po;
    must(xj_plant_options_default(&po), "xj_plant_options_default");
    po.f_max = 92.3;
    XjPlant *plant = NULL;
    must(xj_plant_new(robot, &po, &plant), "xj_plant_new");
    XjWall wall = {-0.22, 1.0, 1e5, 200.0, 0.1};
    must(xj_plant_set_wall(plant, &wall), "xj_plant_set_wall");
    must(xj_plant_set_rest(plant, alpha0, N), "xj_plant_set_rest");

    FILE *log = NULL;
    if (argc > 1) {
        log = fopen(argv[1], "w");
        if (!log) {
            perror(argv[1]);
            return 2;
        }
        fprintf(log, "t,alpha_1,alpha_2,alpha_3,alpha_4,x,y,gamma,f_1,f_2,f_3,f_ext_x,f_ext_y,f_meas_x,f_meas_y,in_contact\n");
    }

    const size_t substeps = 10, steps = 12000;
    const double h = period / (double)substeps;
    double commands[NC] = {0}, alpha[N], alpha_dot[N], force[2];
    double q[M], q_dot[M], q_ddot[M];
    double a_true[N], ad_true[N], ee[3], f_ext[2];
    double f_wall_sum = 0.0, f_max_seen = 0.0, f_min_seen = 1e300;
    size_t contact_steps = 0, wall_samples = 0, first_contact = 0;
    int contact_at_end = 1;
    for (size_t k = 0; k < steps; k++) {
        const double t = (double)k * period;
        must(xj_sensors_measure(sensors, plant, commands, NC, alpha, N, alpha_dot, N, force, 2), "xj_sensors_measure");
        must(xj_plant_observe(plant, a_true, N, ad_true, N, ee, 3, f_ext, 2), "xj_plant_observe");
        must(xj_trajectory_eval(tr, t, q, q_dot, q_ddot, M), "xj_trajectory_eval");
        int s = xj_controller_step(ctrl, alpha, N, alpha_dot, N, force, 2, q, q_dot, q_ddot, M, NULL, 0, period, commands, NC);
        if (s != XJ_OK) {
            /* in a live loop: keep the last safe tensions, or stop; here a failure */
            char msg[512];
            xj_controller_last_error(ctrl, msg, sizeof msg);
            fprintf(stderr, "step at t = %.3f s: status %d: %s\n", t, s, msg);
            return 1;
        }
        XjDiagnostics d;
        must(xj_controller_diagnostics(ctrl, &d, NULL, 0, NULL, 0, NULL, 0), "xj_controller_diagnostics");
        int32_t clamped;
        must(xj_plant_set_commands(plant, commands, NC, &clamped), "xj_plant_set_commands");
        if (log) {
            fprintf(log, "%.17g", t);
            for (int i = 0; i < N; i++) fprintf(log, ",%.17g", a_true[i]);
            for (int i = 0; i < 3; i++) fprintf(log, ",%.17g", ee[i]);
            for (int j = 0; j < NC; j++) fprintf(log, ",%.17g", commands[j]);
            fprintf(log, ",%.17g,%.17g,%.17g,%.17g,%d\n", f_ext[0], f_ext[1], force[0], force[1], d.in_contact);
        }
        for (int j = 0; j < NC; j++) {
            if (commands[j] > f_max_seen) f_max_seen = commands[j];
            if (commands[j] < f_min_seen) f_min_seen = commands[j];
        }
        if (d.in_contact) {
            if (!contact_steps) first_contact = k;
            contact_steps++;
        }
        /* the force on the wall during the pauses at the bottom and the top (t in 5.5-6 s, 9.5-10 s) */
        if ((t >= 5.5 && t < 6.0) || (t >= 9.5 && t < 10.0)) {
            f_wall_sum += f_ext[0];
            wall_samples++;
        }
        contact_at_end = d.in_contact;
        must(xj_plant_step(plant, h, substeps), "xj_plant_step");
    }
    must(xj_plant_observe(plant, a_true, N, ad_true, N, ee, 3, f_ext, 2), "xj_plant_observe");
    const double f_wall = f_wall_sum / (double)wall_samples;
    printf("fig11 (C ABI): contact from t = %.3f s for %.3f s, mean wall force %.3f N (desired 3 N), "
           "tensions in [%.2f, %.2f] N, end at (%.4f, %.4f) m\n",
           (double)first_contact * period, (double)contact_steps * period, f_wall, f_min_seen, f_max_seen, ee[0], ee[1]);
    check(contact_steps > 5000, "in contact for more than 5 s");
    check(first_contact * period > 0.3 && first_contact * period < 1.5, "contact during the first motion");
    check(fabs(f_wall - 3.0) < 0.3, "the wall force at the pauses within 10 % of 3 N");
    check(f_min_seen >= 10.0 - 1e-9 && f_max_seen <= 92.3 + 1e-9, "tensions within [f_min, f_max]");
    check(!contact_at_end, "the supervisor left the contact at the end");
    check(fabs(ee[0] + 0.19) < 5e-3 && fabs(ee[1] - 0.34) < 5e-3, "back at the start within 5 mm");

    if (log) fclose(log);
    xj_trajectory_free(tr);
    xj_plant_free(plant);
    xj_sensors_free(sensors);
    xj_controller_free(ctrl);
    xj_robot_free(robot);
    if (failures) {
        fprintf(stderr, "fig11_loop: %d check(s) failed\n", failures);
        return 1;
    }
    printf("fig11_loop: all checks passed\n");
    return 0;
}
