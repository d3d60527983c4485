/* A 3D pick-and-place of the 4J3C robot on a revolute base (preset 4j3c-spatial) through the
 * C ABI: PCTC on the end effector's (x, y, z) with the base motor, triple poles at -10 rad/s,
 * control at 1 ms, the rigid-cable plant by RK4 at 0.2 ms; the loop of xjoint's
 * simulate_spatial (xjoint.papers.spatial.pick_and_place), call for call.
 *
 *   spatial_pick_place PICK_X PICK_Y PICK_Z [log.csv]
 *
 * From the rest pose to the pick point in 1.5 s (quintic) after 0.5 s, a 0.5 s stop, back in
 * 1.5 s, and 0.5 s more. The log has one row per control period at full precision (%.17g):
 * t, q0..q4, tensions0..2, base_torque, y0..2 (the controlled coordinates). Exit status 0
 * when the run tracks within 2 mm and keeps the tensions in [f_min, f_max]. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "xjoint.h"

#define ND 5
#define NC 3
#define M 3

static void must(int status, const char *call) {
    if (status != XJ_OK) {
        char msg[512];
        xj_last_error(msg, sizeof msg);
        fprintf(stderr, "%s: status %d: %s\n", call, status, msg);
        exit(2);
    }
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: spatial_pick_place PICK_X PICK_Y PICK_Z [log.csv]\n");
        return 2;
    }
    double pick[M] = {strtod(argv[1], NULL), strtod(argv[2], NULL), strtod(argv[3], NULL)};
    XjSpatialRobot *robot = NULL;
    must(xj_spatial_robot_from_preset("4j3c-spatial", &robot), "xj_spatial_robot_from_preset");
    size_t nd, nj, nc;
    must(xj_spatial_robot_sizes(robot, &nd, &nj, &nc), "xj_spatial_robot_sizes");
    if (nd != ND || nc != NC) {
        fprintf(stderr, "unexpected sizes %zu %zu\n", nd, nc);
        return 2;
    }
    XjSpatialController *ctrl = NULL;
    must(xj_spatial_controller_new(robot, "pctc", "x,y,z", 10.0, 10.0, 92.3, &ctrl), "xj_spatial_controller_new");

    double q[ND] = {0.0}, v[ND] = {0.0};
    must(xj_spatial_robot_rest_pose(robot, q + 1, ND - 1), "xj_spatial_robot_rest_pose");
    double start[M];
    must(xj_spatial_controller_task_values(ctrl, q, ND, v, ND, start, M), "xj_spatial_controller_task_values");
    XjTrajectory *traj = NULL;
    must(xj_trajectory_new(start, M, &traj), "xj_trajectory_new");
    must(xj_trajectory_pause(traj, 0.5), "pause");
    must(xj_trajectory_move_to(traj, pick, M, 1.5, XJ_QUINTIC), "move_to");
    must(xj_trajectory_pause(traj, 0.5), "pause");
    must(xj_trajectory_move_to(traj, start, M, 1.5, XJ_QUINTIC), "move_to");
    must(xj_trajectory_pause(traj, 0.5), "pause");
    double duration;
    must(xj_trajectory_duration(traj, &duration), "duration");

    FILE *log = argc > 4 ? fopen(argv[4], "w") : NULL;
    if (argc > 4 && !log) {
        perror(argv[4]);
        return 2;
    }
    if (log) {
        fprintf(log, "t,q0,q1,q2,q3,q4,f0,f1,f2,base_torque,y0,y1,y2\n");
    }
    const double period = 1e-3, h = 2e-4;
    const int substeps = 5;
    const long ticks = lround(duration / period);
    double worst = 0.0, f_lo = INFINITY, f_hi = 0.0;
    for (long tick = 0; tick <= ticks; tick++) {
        double t = (double)tick * period;
        double r[M], rd[M], rdd[M], f[NC], tau, y[M];
        must(xj_trajectory_eval(traj, t, r, rd, rdd, M), "xj_trajectory_eval");
        must(xj_spatial_controller_step(ctrl, q, ND, v, ND, r, rd, rdd, M, period, f, NC, &tau), "xj_spatial_controller_step");
        must(xj_spatial_controller_task_values(ctrl, q, ND, v, ND, y, M), "task_values");
        double e = sqrt((y[0] - r[0]) * (y[0] - r[0]) + (y[1] - r[1]) * (y[1] - r[1]) + (y[2] - r[2]) * (y[2] - r[2]));
        worst = e > worst ? e : worst;
        for (int j = 0; j < NC; j++) {
            f_lo = f[j] < f_lo ? f[j] : f_lo;
            f_hi = f[j] > f_hi ? f[j] : f_hi;
        }
        if (log) {
            fprintf(log, "%.17g", t);
            for (int i = 0; i < ND; i++) fprintf(log, ",%.17g", q[i]);
            for (int j = 0; j < NC; j++) fprintf(log, ",%.17g", f[j]);
            fprintf(log, ",%.17g", tau);
            for (int k = 0; k < M; k++) fprintf(log, ",%.17g", y[k]);
            fprintf(log, "\n");
        }
        if (tick == ticks) break;
        for (int s = 0; s < substeps; s++) {
            must(xj_spatial_robot_rk4_step(robot, q, ND, v, ND, f, NC, tau, h), "xj_spatial_robot_rk4_step");
        }
    }
    if (log) fclose(log);
    xj_trajectory_free(traj);
    xj_spatial_controller_free(ctrl);
    xj_spatial_robot_free(robot);
    printf("spatial pick-and-place through the C ABI: max tracking error %.3g mm, tensions in [%.2f, %.2f] N\n", worst * 1e3,
           f_lo, f_hi);
    return (worst < 2e-3 && f_lo >= 10.0 - 1e-9 && f_hi <= 92.3 + 1e-9) ? 0 : 1;
}
