/* Seed 000 §V-B, Fig. 11 through the C ABI: the 4J3C robot with its force
 * sensor, the contact supervisor (PCTC to the wall, PHFMC at 3 N moving along
 * it, PCTC to leave), a 1 kHz loop against the C plant with a wall at x = -0.22 m,
 * 19-bit joint encoders, 30 Hz Butterworth filters on the velocities and the force.
 * The robot and the controller come from the scenario file
 * examples/seed000-fig11-phfmc-wall.toml (xj_controller_from_file); its other
 * tables (start, path, wall, plant, sensors) are set here with the same values.
 *
 *   fig11_loop SCENARIO.toml [log.csv]   runs 12 s, checks the run, writes the log if asked
 *
 * The log has the columns of `xjoint simulate`'s CSV (SimResult.columns: t,
 * alpha0.., alpha_dot0.., alpha_meas0.., alpha_dot_meas0.., x, y, gamma, q_d0..,
 * f0.. (motor tensions), t_c0.. (cable tensions), theta0.., x_c0.., f_ext_x,
 * f_ext_y, f_meas_x, f_meas_y, saturated, clamped, in_contact, lambda,
 * min_cable, w0.., Gamma0.., padded with nan where a mode has fewer), one row
 * per control period, at full precision (%.17g, which reads back exactly).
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

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: fig11_loop SCENARIO.toml [log.csv]\n");
        return 2;
    }
    /* the plant's robot ([robot]) and the controller ([controller], on its own model) */
    XjRobot *robot = NULL;
    XjController *ctrl = NULL;
    must(xj_controller_from_file(argv[1], &robot, &ctrl), "xj_controller_from_file");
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

    const size_t substeps = 10, steps = 12000;
    /* the log, kept in memory: w and Gamma are padded to their widest over the run */
    enum { FIXED = 1 + 4 * N + 3 + M + 4 * NC + 4 + 5, WCAP = N + 3, GCAP = N + NC };
    double *rows = malloc(steps * FIXED * sizeof *rows), *wlog = malloc(steps * WCAP * sizeof *wlog),
           *glog = malloc(steps * GCAP * sizeof *glog);
    size_t *wlen = malloc(steps * sizeof *wlen), *glen = malloc(steps * sizeof *glen);
    if (!rows || !wlog || !glog || !wlen || !glen) return 2;
    double bars[N], theta[NC], t_c[NC], x_c[NC];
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
        must(xj_plant_encoders(plant, bars, N, theta, NC), "xj_plant_encoders");
        XjDiagnostics d;
        must(xj_controller_diagnostics(ctrl, &d, glog + k * GCAP, GCAP, wlog + k * WCAP, WCAP, NULL, 0), "diagnostics");
        wlen[k] = d.n_w;
        glen[k] = d.n_gamma;
        int32_t clamped;
        must(xj_plant_set_commands(plant, commands, NC, &clamped), "xj_plant_set_commands");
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
        /* the cable tensions and elongations of the first plant step, as simulate logs them */
        must(xj_plant_step(plant, h, 1), "xj_plant_step");
        must(xj_plant_tensions(plant, t_c, NC), "xj_plant_tensions");
        must(xj_plant_elongations(plant, x_c, NC), "xj_plant_elongations");
        must(xj_plant_step(plant, h, substeps - 1), "xj_plant_step");
        double *row = rows + k * FIXED;
        size_t c = 0;
        row[c++] = t;
        for (int i = 0; i < N; i++) row[c++] = a_true[i];
        for (int i = 0; i < N; i++) row[c++] = ad_true[i];
        for (int i = 0; i < N; i++) row[c++] = alpha[i];
        for (int i = 0; i < N; i++) row[c++] = alpha_dot[i];
        for (int i = 0; i < 3; i++) row[c++] = ee[i];
        for (int i = 0; i < M; i++) row[c++] = q[i];
        for (int j = 0; j < NC; j++) row[c++] = commands[j];
        for (int j = 0; j < NC; j++) row[c++] = t_c[j];
        for (int j = 0; j < NC; j++) row[c++] = theta[j];
        for (int j = 0; j < NC; j++) row[c++] = x_c[j];
        row[c++] = f_ext[0];
        row[c++] = f_ext[1];
        row[c++] = force[0];
        row[c++] = force[1];
        row[c++] = d.any_saturated;
        row[c++] = clamped;
        row[c++] = d.in_contact;
        row[c++] = d.lambda;
        row[c++] = d.min_cable;
        if (c != FIXED) {
            fprintf(stderr, "fig11_loop: %zu log columns written, %d expected\n", c, (int)FIXED);
            return 2;
        }
    }
    if (argc > 2) {
        FILE *log = fopen(argv[2], "w");
        if (!log) {
            perror(argv[2]);
            return 2;
        }
        size_t w_dim = 0, g_dim = 0;
        for (size_t k = 0; k < steps; k++) {
            if (wlen[k] > w_dim) w_dim = wlen[k];
            if (glen[k] > g_dim) g_dim = glen[k];
        }
        fprintf(log, "t");
        const char *blocks[] = {"alpha", "alpha_dot", "alpha_meas", "alpha_dot_meas"};
        for (int b = 0; b < 4; b++)
            for (int i = 0; i < N; i++) fprintf(log, ",%s%d", blocks[b], i);
        fprintf(log, ",x,y,gamma");
        for (int i = 0; i < M; i++) fprintf(log, ",q_d%d", i);
        const char *cables[] = {"f", "t_c", "theta", "x_c"};
        for (int b = 0; b < 4; b++)
            for (int j = 0; j < NC; j++) fprintf(log, ",%s%d", cables[b], j);
        fprintf(log, ",f_ext_x,f_ext_y,f_meas_x,f_meas_y,saturated,clamped,in_contact,lambda,min_cable");
        for (size_t i = 0; i < w_dim; i++) fprintf(log, ",w%zu", i);
        for (size_t i = 0; i < g_dim; i++) fprintf(log, ",Gamma%zu", i);
        fprintf(log, "\n");
        for (size_t k = 0; k < steps; k++) {
            for (size_t c = 0; c < FIXED; c++) fprintf(log, c ? ",%.17g" : "%.17g", rows[k * FIXED + c]);
            for (size_t i = 0; i < w_dim; i++) {
                if (i < wlen[k])
                    fprintf(log, ",%.17g", wlog[k * WCAP + i]);
                else
                    fprintf(log, ",nan");
            }
            for (size_t i = 0; i < g_dim; i++) {
                if (i < glen[k])
                    fprintf(log, ",%.17g", glog[k * GCAP + i]);
                else
                    fprintf(log, ",nan");
            }
            fprintf(log, "\n");
        }
        fclose(log);
    }
    free(rows);
    free(wlog);
    free(glog);
    free(wlen);
    free(glen);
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
