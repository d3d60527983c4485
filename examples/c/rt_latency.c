/* xjoint-rt-latency: the latency of the C ABI's control calls, timed one by one
 * with CLOCK_MONOTONIC, in a closed loop against the C plant (the plant's steps
 * are not timed: on the real robot they are the robot).
 *
 *   xjoint-rt-latency [--steps N] [--rt] [--paced] [--case WORD] [--csv FILE] [--histogram FILE]
 *
 * Cases: each controller on the 4J3C robot (seed 000 Fig. 11 path and wall,
 * 19-bit encoders, 30 Hz filters, force noise), the joint CTC on the 3-X robot
 * with the motor-encoder estimator, PCTC on the 26-joint, 4-cable chain (its
 * closed loop is unstable at these poses, as its linearisation says: the plant
 * is held at the start pose and the reference moves). Per
 * case two timings per period: the controller step alone, and the sensor chain
 * (xj_sensors_measure: it also evaluates the plant's model, which a real loop
 * does not) plus the step. Prints p50, p99, p99.9 and max in microseconds.
 * --rt: mlockall(MCL_CURRENT | MCL_FUTURE) and SCHED_FIFO priority 80 first
 * (says so when the machine refuses). Flat out (the default) a SCHED_FIFO task
 * that never sleeps is throttled by the kernel (sched_rt_runtime_us: 50 ms of
 * every second by default), which shows in the max; --paced sleeps to the next
 * 1 ms deadline (clock_nanosleep, absolute) as a real loop does (10^6 steps then
 * take 17 minutes per case). --case: only the cases whose label contains WORD.
 * --csv: the table as CSV. --histogram: the counts per bin (10 log-spaced bins
 * per decade from 0.01 us) of every case as CSV, for examples/c/plot_latency.py. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "xjoint.h"

static void must(int status, const char *call) {
    if (status != XJ_OK) {
        char msg[512];
        xj_last_error(msg, sizeof msg);
        fprintf(stderr, "%s: status %d: %s\n", call, status, msg);
        exit(2);
    }
}

static inline double now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct {
    double p50, p99, p999, max;
} Stats;

static Stats stats(double *v, size_t n) {
    qsort(v, n, sizeof *v, by_value);
    Stats s = {v[(size_t)(0.5 * (double)(n - 1))], v[(size_t)(0.99 * (double)(n - 1))], v[(size_t)(0.999 * (double)(n - 1))],
               v[n - 1]};
    return s;
}

typedef struct {
    const char *label;
    const char *preset; /* NULL: the chain */
    const char *controller;
    int joints_from_motors;
    int wall;
    /* the plant held at the start pose (not stepped): a loop that would diverge */
    int hold_plant;
} Case;

#define MAXJ 32
#define MAXC 8

static int paced = 0;
static FILE *histogram = NULL;

/* Counts of `v` (sorted or not) in 10 log-spaced bins per decade from 0.01 us to 1 s. */
static void write_histogram(const char *label, const char *what, const double *v, size_t n) {
    enum { BINS = 80 };
    size_t count[BINS] = {0};
    for (size_t k = 0; k < n; k++) {
        double b = 10.0 * log10(v[k] / 0.01);
        int i = b < 0.0 ? 0 : (b >= BINS ? BINS - 1 : (int)b);
        count[i]++;
    }
    for (int i = 0; i < BINS; i++)
        if (count[i]) fprintf(histogram, "\"%s\",%s,%.6g,%.6g,%zu\n", label, what, 0.01 * pow(10.0, i / 10.0), 0.01 * pow(10.0, (i + 1) / 10.0), count[i]);
}

static void run_case(const Case *c, size_t steps, FILE *csv, double *t_step, double *t_chain) {
    XjRobot *robot = NULL;
    if (c->preset)
        must(xj_robot_from_preset(c->preset, &robot), "robot");
    else
        must(xj_robot_chain(26, 4, &robot), "chain");
    size_t n, nc, no;
    must(xj_robot_sizes(robot, &n, &nc, &no), "sizes");
    double alpha0[MAXJ] = {0}, f0[MAXC], res, zeros[MAXJ] = {0}, ee0[3];
    uint32_t mc;
    if (c->joints_from_motors) {
        for (size_t i = 0; i < n; i++) alpha0[i] = 0.05;
    } else if (c->preset) {
        XjTarget t[2] = {{XJ_TARGET_X, 0, -0.19}, {XJ_TARGET_Y, 0, 0.34}};
        must(xj_robot_equilibrium(robot, t, 2, 10.0, NULL, 0, NULL, 0, alpha0, n, f0, nc, &mc, &res), "equilibrium");
    } else {
        /* the chain: its pose at rest with 10 N per cable is a fine start; reduced angles of the metamodules */
        XjTarget t[3] = {{XJ_TARGET_REDUCED, 0, 0.05}, {XJ_TARGET_REDUCED, 1, 0.05}, {XJ_TARGET_REDUCED, 2, -0.05}};
        must(xj_robot_equilibrium(robot, t, nc - 1, 10.0, NULL, 0, NULL, 0, alpha0, n, f0, nc, &mc, &res), "equilibrium");
    }
    must(xj_robot_evaluate(robot, alpha0, n, zeros, n), "evaluate");
    must(xj_robot_end_effector(robot, ee0, 3), "ee");
    XjController *ctrl = NULL;
    must(xj_controller_from_toml(robot, c->controller, &ctrl), c->label);
    XjControllerSizes cs;
    must(xj_controller_sizes(ctrl, &cs), "sizes");
    const size_t m = cs.n_reference;
    /* the path: Fig. 11's on the 4J3C (12 s, repeated), else 2 cm (or 0.1 rad) out and back in 4 s */
    XjTrajectory *tr = NULL;
    double start[MAXJ];
    for (size_t i = 0; i < m; i++) start[i] = (m == n) ? alpha0[i] : ee0[i];
    must(xj_trajectory_new(start, m, &tr), "trajectory");
    double to[MAXJ];
    memcpy(to, start, sizeof to);
    if (c->wall) {
        const double p[4][2] = {{-0.23, 0.34}, {-0.23, 0.29}, {-0.23, 0.34}, {-0.19, 0.34}};
        const double d[4] = {1.0, 3.0, 3.0, 1.0};
        for (int k = 0; k < 4; k++) {
            must(xj_trajectory_move_to(tr, p[k], 2, d[k], XJ_CYCLOIDAL), "move");
            must(xj_trajectory_pause(tr, 1.0), "pause");
        }
    } else {
        to[0] += (m == n) ? 0.1 : -0.02;
        must(xj_trajectory_move_to(tr, to, m, 2.0, XJ_CYCLOIDAL), "move");
        must(xj_trajectory_move_to(tr, start, m, 2.0, XJ_CYCLOIDAL), "move");
    }
    double cycle;
    must(xj_trajectory_duration(tr, &cycle), "duration");

    XjSensorOptions so;
    must(xj_sensor_options_default(&so), "sensor options");
    if (c->joints_from_motors) {
        so.joints = XJ_JOINTS_MOTOR_ENCODERS;
        so.motor_resolution = 2.0 * M_PI / 4096.0;
    } else {
        so.joints = XJ_JOINTS_ENCODERS;
        so.joint_resolution = 2.0 * M_PI / 524288.0;
        so.force_noise = 0.05;
        so.force_filter_hz = 30.0;
        so.seed = 11;
    }
    so.velocity_filter_hz = 30.0;
    const double period = 1e-3;
    XjSensors *sensors = NULL;
    must(xj_sensors_new(robot, &so, period, &sensors), "sensors");
    XjPlantOptions po;
    must(xj_plant_options_default(&po), "plant options");
    XjPlant *plant = NULL;
    must(xj_plant_new(robot, &po, &plant), "plant");
    if (c->wall) {
        XjWall w = {-0.22, 1.0, 1e5, 200.0, 0.1};
        must(xj_plant_set_wall(plant, &w), "wall");
    }
    must(xj_plant_set_rest(plant, alpha0, n), "rest");
    const size_t substeps = 10;

    double commands[MAXC] = {0}, a[MAXJ], ad[MAXJ], f[2], q[MAXJ], qd[MAXJ], qdd[MAXJ];
    struct timespec deadline;
    clock_gettime(CLOCK_MONOTONIC, &deadline);
    for (size_t k = 0; k < steps; k++) {
        if (paced) {
            deadline.tv_nsec += 1000000;
            if (deadline.tv_nsec >= 1000000000) {
                deadline.tv_nsec -= 1000000000;
                deadline.tv_sec++;
            }
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, NULL);
        }
        const double t = fmod((double)k * period, cycle);
        must(xj_trajectory_eval(tr, t, q, qd, qdd, m), "eval");
        const double t0 = now_us();
        must(xj_sensors_measure(sensors, plant, commands, nc, a, n, ad, n, f, 2), "measure");
        const double t1 = now_us();
        int s = xj_controller_step(ctrl, a, n, ad, n, f, 2, q, qd, qdd, m, NULL, 0, period, commands, nc);
        const double t2 = now_us();
        if (s != XJ_OK) {
            char msg[512];
            xj_controller_last_error(ctrl, msg, sizeof msg);
            fprintf(stderr, "%s: step %zu: %s\n", c->label, k, msg);
            exit(1);
        }
        t_step[k] = t2 - t1;
        t_chain[k] = t2 - t0;
        if (!c->hold_plant) {
            must(xj_plant_set_commands(plant, commands, nc, NULL), "commands");
            must(xj_plant_step(plant, period / (double)substeps, substeps), "plant step");
        }
    }
    if (histogram) {
        write_histogram(c->label, "step", t_step, steps);
        write_histogram(c->label, "sensors+step", t_chain, steps);
    }
    Stats s1 = stats(t_step, steps), s2 = stats(t_chain, steps);
    printf("| %-34s | %7.2f | %7.2f | %7.2f | %8.1f | %7.2f | %7.2f | %7.2f | %8.1f |\n", c->label, s1.p50, s1.p99, s1.p999, s1.max,
           s2.p50, s2.p99, s2.p999, s2.max);
    fflush(stdout);
    if (csv)
        fprintf(csv, "\"%s\",%zu,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", c->label, steps, s1.p50, s1.p99, s1.p999, s1.max, s2.p50,
                s2.p99, s2.p999, s2.max);
    xj_trajectory_free(tr);
    xj_plant_free(plant);
    xj_sensors_free(sensors);
    xj_controller_free(ctrl);
    xj_robot_free(robot);
}

int main(int argc, char **argv) {
    size_t steps = 1000000;
    int rt = 0;
    const char *csv_path = NULL, *only = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--steps") && i + 1 < argc)
            steps = (size_t)strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--rt"))
            rt = 1;
        else if (!strcmp(argv[i], "--paced"))
            paced = 1;
        else if (!strcmp(argv[i], "--case") && i + 1 < argc)
            only = argv[++i];
        else if (!strcmp(argv[i], "--histogram") && i + 1 < argc) {
            histogram = fopen(argv[++i], "w");
            if (!histogram) {
                perror(argv[i]);
                return 2;
            }
            fprintf(histogram, "case,timing,bin_low_us,bin_high_us,count\n");
        } else if (!strcmp(argv[i], "--csv") && i + 1 < argc)
            csv_path = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--steps N] [--rt] [--paced] [--case WORD] [--csv FILE] [--histogram FILE]\n", argv[0]);
            return 2;
        }
    }
    if (steps < 1000) steps = 1000;
    const char *mode = "plain (no mlockall, normal scheduling)";
    if (rt) {
        int locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
        int e1 = errno;
        struct sched_param sp = {.sched_priority = 80};
        int fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
        int e2 = errno;
        static char buf[256];
        snprintf(buf, sizeof buf, "mlockall %s, SCHED_FIFO 80 %s", locked ? "on" : strerror(e1), fifo ? "on" : strerror(e2));
        mode = buf;
        if (!locked || !fifo) printf("note: the machine refused part of the real-time set-up (%s)\n", buf);
    }
    double *t_step = malloc(steps * sizeof *t_step), *t_chain = malloc(steps * sizeof *t_chain);
    if (!t_step || !t_chain) return 2;
    FILE *csv = csv_path ? fopen(csv_path, "w") : NULL;
    if (csv) fprintf(csv, "case,steps,step_p50_us,step_p99_us,step_p999_us,step_max_us,chain_p50_us,chain_p99_us,chain_p999_us,chain_max_us\n");
    printf("xjoint-rt-latency: %zu steps per case, %s, %s\n", steps, mode, paced ? "paced at 1 kHz" : "flat out");
    printf("step: xj_controller_step alone; chain: xj_sensors_measure + xj_controller_step; microseconds\n");
    printf("| %-34s | %7s | %7s | %7s | %8s | %7s | %7s | %7s | %8s |\n", "case", "step50", "step99", "step999", "step max",
           "chain50", "chain99", "chain999", "chainmax");
    printf("| %-34s | ------: | ------: | ------: | -------: | ------: | ------: | ------: | -------: |\n", "---");
    static const char *SUP =
        "kind = \"contact-supervisor\"\nforce_outputs = \"x\"\nomega = 12.0\nkp_force = 0.1\nki_force = 10.0\n"
        "f_desired = [3.0]\nf_min = 10.0\nf_max = 92.3";
    const Case cases[] = {
        {"4J3C task-ctc", "4j3c-force", "kind = \"task-ctc\"\nf_max = 92.3", 0, 0, 0},
        {"4J3C pctc", "4j3c-force", "kind = \"pctc\"\nomega = 12.0\nf_max = 92.3", 0, 1, 0},
        {"4J3C phfmc", "4j3c-force", "kind = \"phfmc\"\nomega = 12.0\nf_desired = [3.0]\nf_max = 92.3", 0, 1, 0},
        {"4J3C admittance", "4j3c-force", "kind = \"admittance\"\nk_d = 100.0\nf_max = 92.3", 0, 1, 0},
        {"4J3C contact-supervisor (Fig. 11)", "4j3c-force", SUP, 0, 1, 0},
        {"3-X joint-ctc, motor encoders", "3x-fully-actuated", "kind = \"joint-ctc\"", 1, 0, 0},
        {"26-joint chain pctc (xyg), held", NULL, "kind = \"pctc\"\noutputs = \"xyg\"", 0, 0, 1},
    };
    /* the machine's own jitter: an empty timed region, as often (what the tail of the cases is made of) */
    if (!only) {
        for (size_t k = 0; k < steps; k++) {
            const double t0 = now_us();
            const double t1 = now_us();
            t_step[k] = t1 - t0;
            t_chain[k] = t1 - t0;
        }
        Stats e = stats(t_step, steps);
        printf("| %-34s | %7.2f | %7.2f | %7.2f | %8.1f | %7s | %7s | %7s | %8s |\n", "(empty timed region)", e.p50, e.p99, e.p999,
               e.max, "", "", "", "");
        if (csv) fprintf(csv, "(empty timed region),%zu,%.3f,%.3f,%.3f,%.3f,,,,\n", steps, e.p50, e.p99, e.p999, e.max);
    }
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (!only || strstr(cases[i].label, only)) run_case(&cases[i], steps, csv, t_step, t_chain);
    if (csv) fclose(csv);
    if (histogram) fclose(histogram);
    free(t_step);
    free(t_chain);
    return 0;
}
