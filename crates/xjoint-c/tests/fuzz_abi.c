/* A random harness over the C ABI: a seeded PRNG makes, uses and frees handles of every kind
 * (robot, plant, controller, sensors, trajectory, run, spatial robot, spatial controller),
 * and passes them freed (use after free, double free), of another kind (type confusion),
 * NULL or foreign (a stack or heap address, or one inside a live handle, that no constructor
 * returned), with arrays of the
 * right length, of a wrong length, NULL, or holding NaN / infinities, and finite values far
 * out of range. Every call must return XJ_OK or a documented XjStatus code, and:
 * - a call with an injected fault returns the code of one of its faults (a NULL: XJ_ERR_NULL,
 *   a wrong length: XJ_ERR_SIZE, a NaN / inf: XJ_ERR_NON_FINITE, a handle that is not a live
 *   one of its kind: XJ_ERR_HANDLE; a code out of its enum: XJ_ERR_INVALID), and leaves the
 *   output arrays as they were;
 * - a call without one returns XJ_OK or an error of the computation (XJ_ERR_INVALID,
 *   XJ_ERR_NUMERICAL, XJ_ERR_INFEASIBLE, XJ_ERR_STATE, where the function can raise it);
 * - never XJ_ERR_PANIC, and every error leaves a message (xj_last_error);
 * - on XJ_OK the outputs documented as finite are finite;
 * - no AddressSanitizer / UndefinedBehaviorSanitizer report (every array is malloc'd at the
 *   exact length passed, so a read or write past it is caught).
 * Built and run by `make test-c` under ASan + UBSan.
 * Usage: fuzz_abi [calls (default 100000)] [seed (default 1)]. Prints a tally per entry point
 * (calls, XJ_OK, errors by code) and "N calls, M failures"; exits 1 on a failure. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "xjoint.h"

/* ---- seeded PRNG (splitmix64) ---- */
static uint64_t rng_state = 1;
static uint64_t next_u64(void) {
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static double unit(void) { return (double)(next_u64() >> 11) * 0x1.0p-53; }
static double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
static int chance(double p) { return unit() < p; }
static size_t below(size_t n) { return n == 0 ? 0 : (size_t)(next_u64() % n); }

/* ---- handles ---- */
enum Kind { K_ROBOT, K_PLANT, K_CONTROLLER, K_SENSORS, K_TRAJECTORY, K_RUN, K_SROBOT, K_SCONTROLLER, N_KINDS };
static const char *KIND_NAMES[N_KINDS] = {"robot", "plant", "controller", "sensors",
                                          "trajectory", "run", "spatial robot", "spatial controller"};

typedef struct {
    int kind;
    void *p;
    int live;
    size_t n_joints, n_cables;     /* robot, plant, sensors, controller */
    XjControllerSizes sizes;       /* controller */
    size_t dim;                    /* trajectory */
    size_t n_dof, m;               /* spatial robot (n_dof), spatial controller (n_dof, m) */
    void *robot;                   /* the robot it was made from (controller, plant, sensors) */
} Slot;

#define MAX_SLOTS 96
#define MAX_LIVE 40
static Slot slots[MAX_SLOTS];
static size_t n_slots = 0;

static size_t count_live(void) {
    size_t n = 0;
    for (size_t i = 0; i < n_slots; i++) n += slots[i].live;
    return n;
}

/* The live slot of `kind` at address p, if any (an address freed and given to a new handle). */
static Slot *live_at(int kind, const void *p) {
    for (size_t i = 0; i < n_slots; i++)
        if (slots[i].live && slots[i].kind == kind && slots[i].p == p) return &slots[i];
    return NULL;
}

static Slot *random_slot(int kind, int live) {
    Slot *found[MAX_SLOTS];
    size_t n = 0;
    for (size_t i = 0; i < n_slots; i++)
        if (slots[i].live == live && (kind < 0 || slots[i].kind == kind)) found[n++] = &slots[i];
    return n ? found[below(n)] : NULL;
}

static Slot *random_other_kind(int kind) {
    Slot *found[MAX_SLOTS];
    size_t n = 0;
    for (size_t i = 0; i < n_slots; i++)
        if (slots[i].live && slots[i].kind != kind) found[n++] = &slots[i];
    return n ? found[below(n)] : NULL;
}

/* A slot for a new handle: an empty one, else the oldest freed record (forgotten). */
static Slot *new_slot(void) {
    if (n_slots < MAX_SLOTS) return &slots[n_slots++];
    for (size_t i = 0; i < n_slots; i++)
        if (!slots[i].live) {
            memmove(&slots[i], &slots[i + 1], (n_slots - i - 1) * sizeof(Slot));
            return &slots[n_slots - 1];
        }
    return NULL;
}

/* ---- per-call bookkeeping ---- */
#define B(status) (1u << (unsigned)(-(status)))
#define CORE (B(XJ_ERR_INVALID) | B(XJ_ERR_NUMERICAL) | B(XJ_ERR_INFEASIBLE) | B(XJ_ERR_STATE))

typedef struct {
    const char *name;
    long calls, ok, by_code[11];
} Tally;

typedef struct {
    double *p;
    size_t n;
    int finite;
} Out;

typedef struct {
    unsigned faults;  /* the codes of the faults injected */
    unsigned allowed; /* the errors the computation may raise */
    unsigned also;    /* errors of a precondition checked before the arguments (XJ_ERR_STATE) */
    void *bufs[48];
    int n_bufs;
    Out outs[24];
    int n_outs;
} Call;

static Call call;
static long failures = 0, total_calls = 0;
static const double SENTINEL = -123456.789;
static char foreign_stack[64];
static void *foreign_heap;

static void begin(unsigned allowed) {
    memset(&call, 0, sizeof call);
    call.allowed = allowed;
}

static void *keep(void *p) {
    if (call.n_bufs < 48) call.bufs[call.n_bufs++] = p;
    return p;
}

static void fail(const char *entry, int status, const char *what) {
    failures++;
    char m[512];
    xj_last_error(m, sizeof m);
    if (failures <= 40)
        fprintf(stderr, "FAIL %s: returned %d (faults injected 0x%x): %s; last error: %s\n", entry, status,
                call.faults, what, m);
}

/* Checks the status and the outputs of the call, tallies it, frees its buffers. */
static void finish(Tally *t, int status) {
    total_calls++;
    t->calls++;
    if (status > 0 || status < XJ_ERR_HANDLE) {
        fail(t->name, status, "not a documented XjStatus code");
    } else {
        if (status == XJ_OK) t->ok++;
        else t->by_code[-status]++;
        /* an argument out of its range (XJ_ERR_INVALID) is found by the computation, with its errors */
        if (call.faults & B(XJ_ERR_INVALID)) call.also |= CORE;
        if (status == XJ_ERR_PANIC) fail(t->name, status, "a panic crossed into a status");
        else if (call.faults && !(status != XJ_OK && (B(status) & (call.faults | call.also))))
            fail(t->name, status, "not the code of an injected fault");
        else if (!call.faults && status != XJ_OK && !(B(status) & call.allowed))
            fail(t->name, status, "an error this call cannot raise on valid input");
        /* every error leaves a message, but those of the calls that copy one (they keep it) */
        if (status != XJ_OK && !strstr(t->name, "last_error")) {
            char m[512] = {0};
            if (xj_last_error(m, sizeof m) != XJ_OK || m[0] == 0) fail(t->name, status, "no message");
        }
        /* a layer error (NULL, size, non-finite, handle) leaves the outputs as they were */
        int layer = status == XJ_ERR_NULL || status == XJ_ERR_SIZE || status == XJ_ERR_NON_FINITE ||
                    status == XJ_ERR_HANDLE;
        for (int i = 0; i < call.n_outs; i++) {
            Out *o = &call.outs[i];
            for (size_t k = 0; k < o->n; k++) {
                if (layer && o->p[k] != SENTINEL) {
                    fail(t->name, status, "an output written on an error");
                    break;
                }
                if (status == XJ_OK && o->finite && !isfinite(o->p[k])) {
                    fail(t->name, status, "a non-finite output on success");
                    break;
                }
            }
        }
    }
    for (int i = 0; i < call.n_bufs; i++) free(call.bufs[i]);
}

/* ---- arguments ---- */
typedef struct {
    void *p;
    Slot *s; /* the live slot it designates, NULL when it is not a live handle of the kind */
} H;

/* A handle argument of `kind`: mostly a live one; else NULL, a freed one, one of another kind,
 * or a foreign address. `nullable` (a free) accepts NULL. */
static H handle_arg(int kind, int nullable) {
    H h = {NULL, NULL};
    Slot *s = random_slot(kind, 1);
    if (s && chance(0.85)) {
        h.p = s->p;
        h.s = s;
        return h;
    }
    switch (below(4)) {
    case 0: {
        Slot *freed = random_slot(kind, 0);
        if (freed) {
            h.p = freed->p;
            h.s = live_at(kind, h.p); /* its address may be a new handle's */
            if (!h.s) call.faults |= B(XJ_ERR_HANDLE);
            return h;
        }
        break;
    }
    case 1: {
        Slot *other = random_other_kind(kind);
        if (other) {
            h.p = other->p;
            call.faults |= B(XJ_ERR_HANDLE);
            return h;
        }
        break;
    }
    case 2: {
        /* an address no constructor returned: the caller's stack or heap, or inside a live handle */
        Slot *any = random_slot(-1, 1);
        double r = unit();
        h.p = r < 0.35 ? (void *)foreign_stack : r < 0.7 || !any ? foreign_heap : (void *)((char *)any->p + 8);
        call.faults |= B(XJ_ERR_HANDLE);
        return h;
    }
    default:
        break;
    }
    if (!nullable) call.faults |= B(XJ_ERR_NULL);
    return h;
}

/* The robot a controller (or plant, sensors) was made from, mostly, while it is live: the calls
 * that take both then get past their size checks; else any robot argument. */
static H robot_of(H other) {
    if (other.s && other.s->robot && chance(0.85)) {
        Slot *r = live_at(K_ROBOT, other.s->robot);
        if (r) return (H){r->p, r};
    }
    return handle_arg(K_ROBOT, 0);
}

/* A live trajectory of `dim` coordinates, mostly, else any trajectory argument. */
static H trajectory_of(size_t dim) {
    if (chance(0.85))
        for (size_t i = 0; i < n_slots; i++)
            if (slots[i].live && slots[i].kind == K_TRAJECTORY && slots[i].dim == dim) return (H){slots[i].p, &slots[i]};
    return handle_arg(K_TRAJECTORY, 0);
}

static size_t wrong_length(size_t want) {
    size_t n;
    do n = chance(0.5) && want > 0 ? want - 1 : want + 1 + below(4);
    while (n == want);
    return n;
}

static double any_value(double lo, double hi) {
    return chance(0.03) ? (chance(0.5) ? 1e300 : -1e300) : uniform(lo, hi);
}

/* An input array of `want` values in [lo, hi] (`alt`: a second accepted length, 0 for none;
 * `optional`: (NULL, 0) accepted). Mostly valid; else NULL, a wrong length or a NaN / inf. */
static double *in_arr(size_t want, size_t alt, double lo, double hi, int optional, size_t *n) {
    if (optional && chance(0.3)) {
        *n = 0;
        return NULL;
    }
    double r = unit();
    *n = want;
    if (r < 0.04) {
        if (want == 0 && !optional) { /* (NULL, 0) for an array of length 0 is no fault */
            *n = 0;
            return NULL;
        }
        if (want == 0) *n = 1 + below(3);
        call.faults |= B(XJ_ERR_NULL);
        return NULL;
    }
    if (r < 0.08) {
        *n = wrong_length(want);
        if (*n == alt || (optional && *n == 0)) *n = want + 5;
        call.faults |= B(XJ_ERR_SIZE);
    } else if (alt && chance(0.3)) {
        *n = alt;
    }
    double *p = keep(malloc((*n ? *n : 1) * sizeof(double)));
    for (size_t k = 0; k < *n; k++) p[k] = any_value(lo, hi);
    if (r >= 0.08 && r < 0.13 && *n > 0) {
        const double bad[3] = {NAN, INFINITY, -INFINITY};
        p[below(*n)] = bad[below(3)];
        call.faults |= B(XJ_ERR_NON_FINITE);
    }
    return p;
}

/* An input array whose length is another argument's (`n`, one length for several arrays):
 * exactly n values, sometimes NULL or holding a NaN / inf, never of another length. */
static double *in_same(size_t n, double lo, double hi) {
    if (chance(0.04) && n > 0) {
        call.faults |= B(XJ_ERR_NULL);
        return NULL;
    }
    double *p = keep(malloc((n ? n : 1) * sizeof(double)));
    for (size_t k = 0; k < n; k++) p[k] = any_value(lo, hi);
    if (n > 0 && chance(0.05)) {
        p[below(n)] = NAN;
        call.faults |= B(XJ_ERR_NON_FINITE);
    }
    return p;
}

/* The same for an output: exactly n values, sometimes NULL. */
static double *out_same(size_t n, int finite) {
    if (chance(0.04) && n > 0) {
        call.faults |= B(XJ_ERR_NULL);
        return NULL;
    }
    double *p = keep(malloc((n ? n : 1) * sizeof(double)));
    for (size_t k = 0; k < n; k++) p[k] = SENTINEL;
    if (call.n_outs < 24) call.outs[call.n_outs++] = (Out){p, n, finite};
    return p;
}

/* An output array of `want` values (`room`: a larger one is accepted too; `optional`: (NULL,
 * 0) skips it; `finite`: finite on success). */
static double *out_arr(size_t want, int room, int optional, int finite, size_t *n) {
    if (optional && chance(0.3)) {
        *n = 0;
        return NULL;
    }
    double r = unit();
    *n = want;
    if (r < 0.04 && want > 0) {
        call.faults |= B(XJ_ERR_NULL);
        return NULL;
    }
    if (r < 0.08) {
        *n = wrong_length(want);
        if (room && *n > want) *n = want; /* too large is fine: keep to the faults that are */
        else if (optional && *n == 0) *n = want + 1;
        if (*n != want && !(room && *n > want)) call.faults |= B(XJ_ERR_SIZE);
    } else if (room && chance(0.2)) {
        *n = want + below(3);
    }
    double *p = keep(malloc((*n ? *n : 1) * sizeof(double)));
    for (size_t k = 0; k < *n; k++) p[k] = SENTINEL;
    if (call.n_outs < 24) call.outs[call.n_outs++] = (Out){p, *n, finite};
    return p;
}

/* A required scalar output pointer (NULL sometimes). */
static void *out_ptr(void *p) {
    if (chance(0.03)) {
        call.faults |= B(XJ_ERR_NULL);
        return NULL;
    }
    return p;
}

/* A scalar input in [lo, hi], sometimes NaN / inf. */
static double scalar(double lo, double hi) {
    if (chance(0.04)) {
        call.faults |= B(XJ_ERR_NON_FINITE);
        return chance(0.5) ? NAN : -INFINITY;
    }
    return uniform(lo, hi);
}

/* Sizes of a slot, or plausible ones for a handle that is not live. */
static size_t joints_of(H h) { return h.s ? h.s->n_joints : 1 + below(6); }
static size_t cables_of(H h) { return h.s ? h.s->n_cables : 1 + below(5); }

/* ---- entry points ---- */
enum {
    E_LAST_ERROR, E_ABI_VERSION, E_DISTRIBUTE,
    E_ROBOT_PRESET, E_ROBOT_TOML, E_ROBOT_CHAIN, E_ROBOT_FREE, E_ROBOT_LAST_ERROR, E_ROBOT_SIZES,
    E_ROBOT_EVALUATE, E_ROBOT_EE, E_ROBOT_EE_AT, E_ROBOT_JACOBIAN, E_ROBOT_Z, E_ROBOT_MASS, E_ROBOT_BIAS,
    E_ROBOT_EQUILIBRIUM, E_ROBOT_FD, E_ROBOT_REST,
    E_CTRL_NEW, E_CTRL_FREE, E_CTRL_LAST_ERROR, E_CTRL_KIND, E_CTRL_OUTPUTS, E_CTRL_SIZES, E_CTRL_STEP,
    E_CTRL_RESET, E_CTRL_GET_STATE, E_CTRL_SET_STATE, E_CTRL_DIAGNOSTICS, E_CTRL_LINEARIZE_CF,
    E_CTRL_LINEARIZE, E_STABILITY_MAP, E_TIME_OPTIMAL,
    E_PLANT_NEW, E_PLANT_FREE, E_PLANT_LAST_ERROR, E_PLANT_WALL, E_PLANT_USER_FORCE, E_PLANT_REST,
    E_PLANT_COMMANDS, E_PLANT_STEP, E_PLANT_OBSERVE, E_PLANT_TENSIONS, E_PLANT_ENCODERS, E_PLANT_ELONGATIONS,
    E_SENSORS_NEW, E_SENSORS_FREE, E_SENSORS_LAST_ERROR, E_SENSORS_MEASURE, E_SENSORS_START,
    E_SENSORS_RESTART, E_SENSORS_RAW,
    E_TRAJ_NEW, E_TRAJ_FREE, E_TRAJ_LAST_ERROR, E_TRAJ_MOVE, E_TRAJ_PAUSE, E_TRAJ_DURATION, E_TRAJ_EVAL,
    E_SIMULATE, E_RUN_FREE, E_RUN_LAST_ERROR, E_RUN_ROWS, E_RUN_WIDTH, E_RUN_SERIES,
    E_SROBOT_PRESET, E_SROBOT_TOML, E_SROBOT_FREE, E_SROBOT_LAST_ERROR, E_SROBOT_SIZES, E_SROBOT_EVALUATE,
    E_SROBOT_FD, E_SROBOT_REST, E_SROBOT_RK4,
    E_SCTRL_NEW, E_SCTRL_FREE, E_SCTRL_LAST_ERROR, E_SCTRL_STEP, E_SCTRL_TASK_VALUES,
    N_ENTRIES
};

static Tally tally[N_ENTRIES] = {
    [E_LAST_ERROR] = {"xj_last_error"}, [E_ABI_VERSION] = {"xj_abi_version"},
    [E_DISTRIBUTE] = {"xj_distribute_tensions"}, [E_ROBOT_PRESET] = {"xj_robot_from_preset"},
    [E_ROBOT_TOML] = {"xj_robot_from_toml"}, [E_ROBOT_CHAIN] = {"xj_robot_chain"},
    [E_ROBOT_FREE] = {"xj_robot_free"}, [E_ROBOT_LAST_ERROR] = {"xj_robot_last_error"},
    [E_ROBOT_SIZES] = {"xj_robot_sizes"}, [E_ROBOT_EVALUATE] = {"xj_robot_evaluate"},
    [E_ROBOT_EE] = {"xj_robot_end_effector"}, [E_ROBOT_EE_AT] = {"xj_robot_end_effector_at"},
    [E_ROBOT_JACOBIAN] = {"xj_robot_jacobian"}, [E_ROBOT_Z] = {"xj_robot_cable_matrix"},
    [E_ROBOT_MASS] = {"xj_robot_mass_matrix"}, [E_ROBOT_BIAS] = {"xj_robot_bias"},
    [E_ROBOT_EQUILIBRIUM] = {"xj_robot_equilibrium"}, [E_ROBOT_FD] = {"xj_robot_forward_dynamics"},
    [E_ROBOT_REST] = {"xj_robot_rest_pose"}, [E_CTRL_NEW] = {"xj_controller_from_toml"},
    [E_CTRL_FREE] = {"xj_controller_free"}, [E_CTRL_LAST_ERROR] = {"xj_controller_last_error"},
    [E_CTRL_KIND] = {"xj_controller_kind"}, [E_CTRL_OUTPUTS] = {"xj_controller_outputs"},
    [E_CTRL_SIZES] = {"xj_controller_sizes"}, [E_CTRL_STEP] = {"xj_controller_step"},
    [E_CTRL_RESET] = {"xj_controller_reset"}, [E_CTRL_GET_STATE] = {"xj_controller_get_state"},
    [E_CTRL_SET_STATE] = {"xj_controller_set_state"}, [E_CTRL_DIAGNOSTICS] = {"xj_controller_diagnostics"},
    [E_CTRL_LINEARIZE_CF] = {"xj_controller_linearize_closed_form"},
    [E_CTRL_LINEARIZE] = {"xj_controller_linearize"}, [E_STABILITY_MAP] = {"xj_stability_map"},
    [E_TIME_OPTIMAL] = {"xj_time_optimal"}, [E_PLANT_NEW] = {"xj_plant_new"},
    [E_PLANT_FREE] = {"xj_plant_free"}, [E_PLANT_LAST_ERROR] = {"xj_plant_last_error"},
    [E_PLANT_WALL] = {"xj_plant_set_wall"}, [E_PLANT_USER_FORCE] = {"xj_plant_set_user_force"},
    [E_PLANT_REST] = {"xj_plant_set_rest"}, [E_PLANT_COMMANDS] = {"xj_plant_set_commands"},
    [E_PLANT_STEP] = {"xj_plant_step"}, [E_PLANT_OBSERVE] = {"xj_plant_observe"},
    [E_PLANT_TENSIONS] = {"xj_plant_tensions"}, [E_PLANT_ENCODERS] = {"xj_plant_encoders"},
    [E_PLANT_ELONGATIONS] = {"xj_plant_elongations"}, [E_SENSORS_NEW] = {"xj_sensors_new"},
    [E_SENSORS_FREE] = {"xj_sensors_free"}, [E_SENSORS_LAST_ERROR] = {"xj_sensors_last_error"},
    [E_SENSORS_MEASURE] = {"xj_sensors_measure"}, [E_SENSORS_START] = {"xj_sensors_set_start"},
    [E_SENSORS_RESTART] = {"xj_sensors_restart"}, [E_SENSORS_RAW] = {"xj_sensors_measure_raw"},
    [E_TRAJ_NEW] = {"xj_trajectory_new"}, [E_TRAJ_FREE] = {"xj_trajectory_free"},
    [E_TRAJ_LAST_ERROR] = {"xj_trajectory_last_error"}, [E_TRAJ_MOVE] = {"xj_trajectory_move_to"},
    [E_TRAJ_PAUSE] = {"xj_trajectory_pause"}, [E_TRAJ_DURATION] = {"xj_trajectory_duration"},
    [E_TRAJ_EVAL] = {"xj_trajectory_eval"}, [E_SIMULATE] = {"xj_simulate"}, [E_RUN_FREE] = {"xj_run_free"},
    [E_RUN_LAST_ERROR] = {"xj_run_last_error"}, [E_RUN_ROWS] = {"xj_run_rows"},
    [E_RUN_WIDTH] = {"xj_run_width"}, [E_RUN_SERIES] = {"xj_run_series"},
    [E_SROBOT_PRESET] = {"xj_spatial_robot_from_preset"}, [E_SROBOT_TOML] = {"xj_spatial_robot_from_toml"},
    [E_SROBOT_FREE] = {"xj_spatial_robot_free"}, [E_SROBOT_LAST_ERROR] = {"xj_spatial_robot_last_error"},
    [E_SROBOT_SIZES] = {"xj_spatial_robot_sizes"}, [E_SROBOT_EVALUATE] = {"xj_spatial_robot_evaluate"},
    [E_SROBOT_FD] = {"xj_spatial_robot_forward_dynamics"}, [E_SROBOT_REST] = {"xj_spatial_robot_rest_pose"},
    [E_SROBOT_RK4] = {"xj_spatial_robot_rk4_step"}, [E_SCTRL_NEW] = {"xj_spatial_controller_new"},
    [E_SCTRL_FREE] = {"xj_spatial_controller_free"}, [E_SCTRL_LAST_ERROR] = {"xj_spatial_controller_last_error"},
    [E_SCTRL_STEP] = {"xj_spatial_controller_step"}, [E_SCTRL_TASK_VALUES] = {"xj_spatial_controller_task_values"},
};

/* Records a new handle made by a constructor that returned XJ_OK. */
static Slot *record(int kind, void *p) {
    if (p == NULL) {
        fail(KIND_NAMES[kind], 0, "XJ_OK without a handle");
        return NULL;
    }
    if (live_at(kind, p)) fail(KIND_NAMES[kind], 0, "a new handle at a live handle's address");
    Slot *s = new_slot();
    if (!s) return NULL;
    memset(s, 0, sizeof *s);
    s->kind = kind;
    s->p = p;
    s->live = 1;
    return s;
}

/* A constructor's `*out` after an error: NULL. */
static void null_on_error(const char *entry, int status, const void *out) {
    if (status != XJ_OK && out != NULL) fail(entry, status, "*out not NULL after an error");
}

static const char *ROBOT_PRESETS[] = {"4j3c-force", "3j3c-prototype", "2j2c", "6j4c", "3x-fully-actuated",
                                      "4j4c-orientation", "no-such-robot", "\xff\xfe"};
static const char *ROBOT_TOMLS[] = {"name = 3", "not toml [", "", "[joints]\nn = -1", "preset = 5"};

static void robot_from_preset(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8));
    size_t i = below(8);
    const char *name = chance(0.03) ? NULL : ROBOT_PRESETS[i];
    if (!name) call.faults |= B(XJ_ERR_NULL);
    XjRobot *r = (XjRobot *)foreign_stack, **out = out_ptr(&r);
    int status = xj_robot_from_preset(name, out);
    if (out) null_on_error("xj_robot_from_preset", status, r);
    finish(&tally[E_ROBOT_PRESET], status);
    if (status == XJ_OK) {
        Slot *s = record(K_ROBOT, r);
        size_t no;
        if (s && xj_robot_sizes(r, &s->n_joints, &s->n_cables, &no) != XJ_OK) fail("xj_robot_sizes", -1, "on a new robot");
    }
}

static void robot_from_toml(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8));
    const char *text = chance(0.05) ? NULL : ROBOT_TOMLS[below(5)];
    if (!text) call.faults |= B(XJ_ERR_NULL);
    XjRobot *r = (XjRobot *)foreign_stack, **out = out_ptr(&r);
    int status = xj_robot_from_toml(text, out);
    if (out) null_on_error("xj_robot_from_toml", status, r);
    finish(&tally[E_ROBOT_TOML], status);
    if (status == XJ_OK) xj_robot_free(r); /* none of these texts is a robot: failed above */
}

static void robot_chain(void) {
    begin(B(XJ_ERR_INVALID));
    size_t nj = below(10), nc = below(7);
    if (chance(0.02)) nj = (size_t)1 << 40;
    XjRobot *r = (XjRobot *)foreign_stack, **out = out_ptr(&r);
    int status = xj_robot_chain(nj, nc, out);
    if (out) null_on_error("xj_robot_chain", status, r);
    finish(&tally[E_ROBOT_CHAIN], status);
    if (status == XJ_OK) {
        Slot *s = record(K_ROBOT, r);
        size_t no;
        if (s && xj_robot_sizes(r, &s->n_joints, &s->n_cables, &no) != XJ_OK) fail("xj_robot_sizes", -1, "on a new robot");
    }
}

/* Frees: a live handle (then its record is freed), NULL (XJ_OK), or a fault (XJ_ERR_HANDLE). */
typedef int (*FreeFn)(void *);
static void free_any(int kind, int entry, FreeFn fn) {
    begin(0);
    H h = handle_arg(kind, 1);
    int status = fn(h.p);
    finish(&tally[entry], status);
    if (status == XJ_OK && h.s) h.s->live = 0;
}
static int free_robot(void *p) { return xj_robot_free(p); }
static int free_plant(void *p) { return xj_plant_free(p); }
static int free_ctrl(void *p) { return xj_controller_free(p); }
static int free_sensors(void *p) { return xj_sensors_free(p); }
static int free_traj(void *p) { return xj_trajectory_free(p); }
static int free_run(void *p) { return xj_run_free(p); }
static int free_srobot(void *p) { return xj_spatial_robot_free(p); }
static int free_sctrl(void *p) { return xj_spatial_controller_free(p); }
static const FreeFn FREES[N_KINDS] = {free_robot, free_plant, free_ctrl, free_sensors,
                                      free_traj, free_run, free_srobot, free_sctrl};
static const int FREE_ENTRIES[N_KINDS] = {E_ROBOT_FREE, E_PLANT_FREE, E_CTRL_FREE, E_SENSORS_FREE,
                                          E_TRAJ_FREE, E_RUN_FREE, E_SROBOT_FREE, E_SCTRL_FREE};

/* last_error of every kind: the handle, a buffer of `cap` bytes (0: XJ_ERR_SIZE). */
typedef int (*LastErrorFn)(void *, char *, size_t);
static int le_robot(void *p, char *b, size_t c) { return xj_robot_last_error(p, b, c); }
static int le_plant(void *p, char *b, size_t c) { return xj_plant_last_error(p, b, c); }
static int le_ctrl(void *p, char *b, size_t c) { return xj_controller_last_error(p, b, c); }
static int le_sensors(void *p, char *b, size_t c) { return xj_sensors_last_error(p, b, c); }
static int le_traj(void *p, char *b, size_t c) { return xj_trajectory_last_error(p, b, c); }
static int le_run(void *p, char *b, size_t c) { return xj_run_last_error(p, b, c); }
static int le_srobot(void *p, char *b, size_t c) { return xj_spatial_robot_last_error(p, b, c); }
static int le_sctrl(void *p, char *b, size_t c) { return xj_spatial_controller_last_error(p, b, c); }
static const LastErrorFn LAST_ERRORS[N_KINDS] = {le_robot, le_plant, le_ctrl, le_sensors,
                                                 le_traj, le_run, le_srobot, le_sctrl};
static const int LAST_ERROR_ENTRIES[N_KINDS] = {E_ROBOT_LAST_ERROR, E_PLANT_LAST_ERROR, E_CTRL_LAST_ERROR,
                                                E_SENSORS_LAST_ERROR, E_TRAJ_LAST_ERROR, E_RUN_LAST_ERROR,
                                                E_SROBOT_LAST_ERROR, E_SCTRL_LAST_ERROR};

/* A text buffer of `cap` bytes, malloc'd at that length (0: XJ_ERR_SIZE; NULL: XJ_ERR_NULL). */
static char *text_buf(size_t *cap, int zero_is_fault) {
    *cap = 1 + below(80);
    if (chance(0.04)) {
        call.faults |= B(XJ_ERR_NULL);
        return NULL;
    }
    if (zero_is_fault && chance(0.04)) {
        *cap = 0;
        call.faults |= B(XJ_ERR_SIZE);
    }
    char *b = keep(malloc(*cap ? *cap : 1));
    return b;
}

/* A text written into a buffer of `cap` bytes: NUL-terminated within it. */
static void check_text(const char *entry, int status, const char *b, size_t cap) {
    if (status == XJ_OK && b && cap && memchr(b, 0, cap) == NULL) fail(entry, status, "text not NUL-terminated");
}

static void last_error_any(int kind) {
    begin(0);
    H h = handle_arg(kind, 0);
    size_t cap;
    char *b = text_buf(&cap, 1);
    int status = LAST_ERRORS[kind](h.p, b, cap);
    check_text(tally[LAST_ERROR_ENTRIES[kind]].name, status, b, cap);
    finish(&tally[LAST_ERROR_ENTRIES[kind]], status);
}

static void thread_last_error(void) {
    begin(0);
    size_t cap;
    char *b = text_buf(&cap, 1);
    int status = xj_last_error(b, cap);
    check_text("xj_last_error", status, b, cap);
    finish(&tally[E_LAST_ERROR], status);
}

static void abi_version(void) {
    begin(0);
    uint32_t v = 0;
    uint32_t *p = out_ptr(&v);
    int status = xj_abi_version(p);
    if (status == XJ_OK && v != XJ_ABI_VERSION) fail("xj_abi_version", status, "another version");
    finish(&tally[E_ABI_VERSION], status);
}

static void robot_sizes(void) {
    begin(0);
    H h = handle_arg(K_ROBOT, 0);
    size_t a, b, c;
    size_t *pa = out_ptr(&a), *pb = out_ptr(&b), *pc = out_ptr(&c);
    int status = xj_robot_sizes(h.p, pa, pb, pc);
    if (status == XJ_OK && h.s && (a != h.s->n_joints || b != h.s->n_cables || c != 3))
        fail("xj_robot_sizes", status, "sizes changed");
    finish(&tally[E_ROBOT_SIZES], status);
}

static void robot_evaluate(void) {
    begin(CORE);
    H h = handle_arg(K_ROBOT, 0);
    size_t nj = joints_of(h), na, nd;
    double *a = in_arr(nj, 0, -0.8, 0.8, 0, &na), *ad = in_arr(nj, 0, -2, 2, 0, &nd);
    finish(&tally[E_ROBOT_EVALUATE], xj_robot_evaluate(h.p, a, na, ad, nd));
}

/* The getters of the last evaluation: XJ_ERR_STATE before one. */
static void robot_getter(int entry) {
    begin(B(XJ_ERR_STATE));
    call.also = B(XJ_ERR_STATE);
    H h = handle_arg(K_ROBOT, 0);
    size_t nj = joints_of(h), nc = cables_of(h), n;
    int status;
    switch (entry) {
    case E_ROBOT_EE: { double *o = out_arr(3, 0, 0, 1, &n); status = xj_robot_end_effector(h.p, o, n); break; }
    case E_ROBOT_JACOBIAN: { double *o = out_arr(3 * nj, 0, 0, 1, &n); status = xj_robot_jacobian(h.p, o, n); break; }
    case E_ROBOT_Z: { double *o = out_arr(nj * nc, 0, 0, 1, &n); status = xj_robot_cable_matrix(h.p, o, n); break; }
    case E_ROBOT_MASS: { double *o = out_arr(nj * nj, 0, 0, 1, &n); status = xj_robot_mass_matrix(h.p, o, n); break; }
    default: { double *o = out_arr(nj, 0, 0, 1, &n); status = xj_robot_bias(h.p, o, n); break; }
    }
    finish(&tally[entry], status);
}

static void robot_ee_at(void) {
    begin(CORE);
    H h = handle_arg(K_ROBOT, 0);
    size_t na, n;
    double *a = in_arr(joints_of(h), 0, -1.0, 1.0, 0, &na);
    double *o = out_arr(3, 0, 0, 1, &n);
    finish(&tally[E_ROBOT_EE_AT], xj_robot_end_effector_at(h.p, a, na, o, n));
}

static void robot_equilibrium(void) {
    begin(CORE);
    H h = handle_arg(K_ROBOT, 0);
    size_t nj = joints_of(h), nc = cables_of(h);
    size_t nt = nc > 0 ? nc - 1 : 0;
    if (chance(0.04)) {
        nt = wrong_length(nt);
        call.faults |= B(XJ_ERR_SIZE);
    }
    XjTarget *t = keep(malloc((nt ? nt : 1) * sizeof(XjTarget)));
    for (size_t i = 0; i < nt; i++) {
        int kind = (int)below(5);
        t[i] = (XjTarget){kind, (uint32_t)below(3), kind == XJ_TARGET_X ? uniform(-0.3, 0.3) : uniform(-0.5, 0.5)};
        if (chance(0.01)) { t[i].kind = 9; call.faults |= B(XJ_ERR_INVALID); }
        if (chance(0.01)) { t[i].value = NAN; call.faults |= B(XJ_ERR_NON_FINITE); }
    }
    XjTarget *tp = t;
    if (chance(0.02) && nt > 0) { tp = NULL; call.faults |= B(XJ_ERR_NULL); }
    double f_min = scalar(0, 20);
    if (f_min < 0) call.faults |= B(XJ_ERR_INVALID);
    size_t nf, ns, na, nt2;
    double *f_ext = in_arr(2, 3, -5, 5, 1, &nf), *start = in_arr(nj, 0, -0.5, 0.5, 1, &ns);
    double *a = out_arr(nj, 0, 0, 1, &na), *f = out_arr(nc, 0, 0, 1, &nt2);
    uint32_t mc;
    double res;
    uint32_t *pmc = out_ptr(&mc);
    double *pres = out_ptr(&res);
    finish(&tally[E_ROBOT_EQUILIBRIUM],
           xj_robot_equilibrium(h.p, tp, nt, f_min, f_ext, nf, start, ns, a, na, f, nt2, pmc, pres));
}

static void robot_fd(void) {
    begin(CORE);
    H h = handle_arg(K_ROBOT, 0);
    size_t nj = joints_of(h), nc = cables_of(h), na, nd, nt, nf, no;
    double *a = in_arr(nj, 0, -0.8, 0.8, 0, &na), *ad = in_arr(nj, 0, -2, 2, 0, &nd);
    double *t = in_arr(nc, 0, chance(0.05) ? -20 : 0, 60, 0, &nt); /* a negative tension: XJ_ERR_INVALID */
    double *f = in_arr(2, 3, -5, 5, 1, &nf), *o = out_arr(nj, 0, 0, 1, &no);
    for (size_t k = 0; t && k < nt; k++)
        if (t[k] < 0) call.faults |= B(XJ_ERR_INVALID);
    finish(&tally[E_ROBOT_FD], xj_robot_forward_dynamics(h.p, a, na, ad, nd, t, nt, f, nf, o, no));
}

static void robot_rest(void) {
    begin(CORE);
    H h = handle_arg(K_ROBOT, 0);
    size_t nj = joints_of(h), ns, no;
    double *s = in_arr(nj, 0, -0.5, 0.5, 1, &ns), *o = out_arr(nj, 0, 0, 1, &no);
    double res, *pres = chance(0.3) ? NULL : &res; /* may be NULL */
    finish(&tally[E_ROBOT_REST], xj_robot_rest_pose(h.p, s, ns, o, no, pres));
}

static void distribute(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_INFEASIBLE) | B(XJ_ERR_NUMERICAL));
    size_t cols = 1 + below(5), rows = chance(0.05) ? 0 : 1 + below(cols), na, ng, nl, nu, nt;
    if (rows == 0) call.faults |= B(XJ_ERR_INVALID); /* "A: needs at least one row" */
    double *a = in_arr(rows * cols, 0, -0.05, 0.05, 0, &na), *g = in_arr(rows, 0, -2, 2, 0, &ng);
    double *lo = in_arr(cols, 0, 0, 10, 0, &nl), *up = in_arr(cols, 0, 20, 100, 1, &nu);
    int method = chance(0.03) ? 5 : (int)below(3);
    if (method == 5) call.faults |= B(XJ_ERR_INVALID);
    double *t = out_arr(cols, 0, 0, 1, &nt);
    double lam;
    int32_t mc;
    int status = xj_distribute_tensions(a, na, rows, cols, g, ng, lo, nl, up, nu, (int32_t)below(2), method, t, nt,
                                        chance(0.5) ? &lam : NULL, chance(0.5) ? &mc : NULL);
    if (status == XJ_OK && t && lo)
        for (size_t k = 0; k < cols && k < nt && k < nl; k++)
            if (t[k] < lo[k] - 1e-6 * (1 + fabs(lo[k]))) fail("xj_distribute_tensions", status, "a tension below its lower bound");
    finish(&tally[E_DISTRIBUTE], status);
}

/* ---- controllers ---- */
static const char *CONTROLLER_TABLES[] = {
    "kind = \"pctc\"", "kind = \"pctc\"\nf_max = 92.3", "kind = \"task-ctc\"", "kind = \"phfmc\"\nf_desired = [3.0]",
    "kind = \"admittance\"", "kind = \"contact-supervisor\"\nf_desired = [2.0]", "kind = \"joint-ctc\"",
    "kind = \"pctc\"\nomega = -3.0", "kind = \"nope\"", "kind = [", "kind = \"phfmc\"\nf_desired = [nan]",
};

static void controller_new(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_SIZE) | B(XJ_ERR_NON_FINITE) | B(XJ_ERR_NUMERICAL));
    H h = handle_arg(K_ROBOT, 0);
    const char *table = chance(0.03) ? NULL : CONTROLLER_TABLES[below(11)];
    if (!table) call.faults |= B(XJ_ERR_NULL);
    XjController *c = (XjController *)foreign_stack, **out = out_ptr(&c);
    int status = xj_controller_from_toml(h.p, table, out);
    if (out) null_on_error("xj_controller_from_toml", status, c);
    finish(&tally[E_CTRL_NEW], status);
    if (status == XJ_OK) {
        Slot *s = record(K_CONTROLLER, c);
        if (s) {
            s->robot = h.p;
            if (xj_controller_sizes(c, &s->sizes) != XJ_OK) fail("xj_controller_sizes", -1, "on a new controller");
            s->n_joints = s->sizes.n_joints;
            s->n_cables = s->sizes.n_cables;
        }
    }
}

static XjControllerSizes sizes_of(H h) {
    if (h.s) return h.s->sizes;
    XjControllerSizes z = {1 + below(5), 1 + below(4), 1 + below(3), below(2), below(3), 4, 4};
    return z;
}

static void controller_small(int entry) {
    begin(0);
    H h = handle_arg(K_CONTROLLER, 0);
    int status;
    if (entry == E_CTRL_KIND) {
        int32_t k, *p = out_ptr(&k);
        status = xj_controller_kind(h.p, p);
        if (status == XJ_OK && (k < 0 || k > XJ_JOINT_CTC)) fail("xj_controller_kind", status, "not a kind");
    } else if (entry == E_CTRL_OUTPUTS) {
        call.allowed = B(XJ_ERR_SIZE); /* a buffer too small for the text */
        size_t cap;
        char *b = text_buf(&cap, 1);
        status = xj_controller_outputs(h.p, b, cap);
        check_text("xj_controller_outputs", status, b, cap);
    } else if (entry == E_CTRL_SIZES) {
        XjControllerSizes s, *p = out_ptr(&s);
        status = xj_controller_sizes(h.p, p);
        if (status == XJ_OK && h.s && memcmp(&s, &h.s->sizes, sizeof s) != 0) fail("xj_controller_sizes", status, "sizes changed");
    } else {
        status = xj_controller_reset(h.p);
    }
    finish(&tally[entry], status);
}

static void controller_step(void) {
    begin(CORE);
    H h = handle_arg(K_CONTROLLER, 0);
    XjControllerSizes z = sizes_of(h);
    size_t na, nd, nf, nr, nfd, nt;
    double *a = in_arr(z.n_joints, 0, -0.6, 0.6, 0, &na), *ad = in_arr(z.n_joints, 0, -1, 1, 0, &nd);
    double *f = in_arr(2, 3, -5, 5, 1, &nf);
    double *q = in_arr(z.n_reference, 0, -0.3, 0.4, 0, &nr);
    double *qd = in_same(nr, -0.2, 0.2), *qdd = in_same(nr, -0.2, 0.2); /* one length for the three */
    double *fd = in_arr(z.n_force, 0, 0, 10, 1, &nfd);
    double dt = scalar(1e-4, 1e-2);
    double *t = out_arr(z.n_cables, 0, 0, 1, &nt);
    finish(&tally[E_CTRL_STEP], xj_controller_step(h.p, a, na, ad, nd, f, nf, q, qd, qdd, nr, fd, nfd, dt, t, nt));
}

static void controller_state(int entry) {
    begin(0);
    H h = handle_arg(K_CONTROLLER, 0);
    XjControllerSizes z = sizes_of(h);
    size_t n;
    int status;
    if (entry == E_CTRL_GET_STATE) {
        double *s = out_arr(z.n_state, 0, 0, 1, &n);
        status = xj_controller_get_state(h.p, s, n);
    } else {
        double *s = in_arr(z.n_state, 0, -1, 1, 0, &n);
        call.allowed = B(XJ_ERR_INVALID);
        status = xj_controller_set_state(h.p, s, n);
    }
    finish(&tally[entry], status);
}

static void controller_diagnostics(void) {
    begin(B(XJ_ERR_STATE));
    call.also = B(XJ_ERR_STATE);
    H h = handle_arg(K_CONTROLLER, 0);
    XjControllerSizes z = sizes_of(h);
    XjDiagnostics d, *pd = out_ptr(&d);
    size_t ng = chance(0.3) ? 0 : z.max_gamma, nw = chance(0.3) ? 0 : z.max_w, ns = chance(0.3) ? 0 : z.n_cables;
    double *g = ng ? keep(malloc(ng * sizeof(double))) : NULL, *w = nw ? keep(malloc(nw * sizeof(double))) : NULL;
    uint8_t *s = ns ? keep(malloc(ns)) : NULL;
    if (chance(0.04) && ns > 0) { /* a saturation array of the wrong length */
        ns -= 1;
        call.faults |= B(XJ_ERR_SIZE);
    }
    if (chance(0.03)) { /* a length without its array */
        g = NULL;
        ng = 2;
        call.faults |= B(XJ_ERR_NULL);
    }
    int status = xj_controller_diagnostics(h.p, pd, g, ng, w, nw, s, ns);
    if (status == XJ_OK && (d.n_gamma > z.max_gamma || d.n_w > z.max_w || isinf(d.lambda)))
        fail("xj_controller_diagnostics", status, "lengths beyond the sizes' bounds");
    finish(&tally[E_CTRL_DIAGNOSTICS], status);
}

/* Replaces (alpha, tensions) by the robot's minimum-tension equilibrium at the end effector of
 * alpha (targets x, y, gamma, or joint angles beyond three), when one exists; outside the tally. */
static void model_equilibrium(void *robot, size_t nj, size_t nc, double *alpha, double *tensions) {
    if (nc < 2 || nc - 1 > 8) return;
    double ee[3];
    if (xj_robot_end_effector_at(robot, alpha, nj, ee, 3) != XJ_OK) return;
    XjTarget targets[8];
    for (size_t i = 0; i < nc - 1; i++)
        targets[i] = nc - 1 <= 3 ? (XjTarget){(int32_t)i, 0, ee[i]} : (XjTarget){XJ_TARGET_JOINT, (uint32_t)i, alpha[i]};
    double *a = malloc(nj * sizeof(double)), *f = malloc(nc * sizeof(double)), residual;
    uint32_t min_cable;
    if (xj_robot_equilibrium(robot, targets, nc - 1, 10.0, NULL, 0, NULL, 0, a, nj, f, nc, &min_cable, &residual) == XJ_OK) {
        memcpy(alpha, a, nj * sizeof(double));
        memcpy(tensions, f, nc * sizeof(double));
    }
    free(a);
    free(f);
}

/* A robot of other sizes than the controller's model: XJ_ERR_INVALID or XJ_ERR_SIZE, maybe before
 * the arguments are checked. */
static void other_sizes(H c, H r) {
    if (c.s && r.s && (c.s->n_joints != r.s->n_joints || c.s->n_cables != r.s->n_cables)) {
        call.allowed |= B(XJ_ERR_SIZE) | B(XJ_ERR_INVALID);
        call.also |= B(XJ_ERR_SIZE) | B(XJ_ERR_INVALID);
    }
}

static void controller_linearize_cf(void) {
    begin(CORE);
    H c = handle_arg(K_CONTROLLER, 0), r = robot_of(c);
    other_sizes(c, r);
    XjControllerSizes z = sizes_of(c);
    size_t nj = joints_of(r), nc = cables_of(r), nx = 2 * z.n_joints + z.n_state, na, nt, nA;
    double *a = in_arr(nj, 0, -0.3, 0.3, 0, &na), *t = in_arr(nc, 0, 5, 40, 0, &nt);
    double *A = out_arr(nx * nx, 0, 0, 1, &nA);
    if (r.s && a && t && na == nj && nt == nc && !(call.faults & B(XJ_ERR_NON_FINITE)) && chance(0.7))
        model_equilibrium(r.p, nj, nc, a, t); /* mostly at a model equilibrium, as the function wants */
    finish(&tally[E_CTRL_LINEARIZE_CF], xj_controller_linearize_closed_form(c.p, r.p, a, na, t, nt, A, nA));
}

static void controller_linearize(void) {
    begin(CORE);
    H c = handle_arg(K_CONTROLLER, 0), r = robot_of(c);
    other_sizes(c, r);
    XjControllerSizes z = sizes_of(c);
    size_t nj = joints_of(r), nx = 2 * z.n_joints + z.n_state, na, ns, nr, nfd, nf, nA;
    double *a = in_arr(nj, 0, -0.3, 0.3, 0, &na), *s = in_arr(z.n_state, 0, -0.1, 0.1, 0, &ns);
    double *q = in_arr(z.n_reference, 0, -0.2, 0.3, 0, &nr);
    double *qd = in_same(nr, 0, 0), *qdd = in_same(nr, 0, 0);
    double *fd = in_arr(z.n_force, 0, 0, 5, 1, &nfd), *f = in_arr(2, 3, -2, 2, 1, &nf);
    double eps = scalar(1e-7, 1e-5);
    double *A = out_arr(nx * nx, 0, 0, 1, &nA);
    finish(&tally[E_CTRL_LINEARIZE],
           xj_controller_linearize(c.p, r.p, a, na, s, ns, q, qd, qdd, nr, fd, nfd, f, nf, eps, A, nA));
}

static void stability_map(void) {
    begin(CORE | B(XJ_ERR_SIZE));
    H c = handle_arg(K_CONTROLLER, 0), r = robot_of(c);
    other_sizes(c, r);
    size_t n_axes = 1 + below(2), lengths[2], n_values = 0, n_points = 1;
    for (size_t k = 0; k < n_axes; k++) {
        lengths[k] = 1 + below(2);
        n_values += lengths[k];
        n_points *= lengths[k];
    }
    double *values = keep(malloc(n_values * sizeof(double)));
    for (size_t k = 0; k < n_values; k++) values[k] = uniform(-0.4, 0.4);
    if (chance(0.05)) { values[0] = NAN; call.faults |= B(XJ_ERR_NON_FINITE); }
    size_t nj = joints_of(r), n, nA;
    double *mr = out_arr(n_points, 0, 0, 0, &n); /* NaN where not feasible */
    double *det = keep(malloc(n_points * sizeof(double)));
    uint8_t *feasible = keep(malloc(n_points)), *status_out = keep(malloc(n_points));
    double *alpha = out_arr(n_points * nj, 0, 0, 0, &nA);
    int status = xj_stability_map(r.p, c.p, values, n_values, lengths, n_axes, 10.0, 1, (int32_t)below(2), 0,
                                  mr, feasible, det, status_out, n, alpha, nA);
    finish(&tally[E_STABILITY_MAP], status);
}

static void time_optimal(void) {
    begin(CORE);
    H r = handle_arg(K_ROBOT, 0);
    size_t nj = joints_of(r), nc = cables_of(r), k = 2 + below(2), grid = 2 + below(12), nw, nk, nlo, nhi, nv, nm;
    double *w = in_arr(k * nj, 0, -0.3, 0.3, 0, &nw), *knots = NULL;
    if (call.faults & B(XJ_ERR_SIZE)) {
        if (w && nw % nj == 0 && nw / nj >= 2) call.faults &= ~B(XJ_ERR_SIZE); /* another number of poses: valid */
        else call.faults |= B(XJ_ERR_INVALID); /* not whole poses: "expected at least two poses" */
    }
    size_t poses = w && nw % nj == 0 ? nw / nj : k;
    nk = 0;
    if (chance(0.3) && poses > 0) { /* one increasing knot per pose */
        knots = keep(malloc(poses * sizeof(double)));
        nk = poses;
        for (size_t i = 0; i < poses; i++) knots[i] = (double)i;
    }
    double *lo = in_arr(nc, 0, 1, 5, 0, &nlo), *hi = in_arr(nc, 0, 50, 100, 0, &nhi);
    double *vl = in_arr(nj, 0, 1, 5, 1, &nv), *ml = in_arr(nc, 0, 10, 50, 1, &nm);
    double dur, *pdur = out_ptr(&dur);
    size_t nt, ns, ntt, nq;
    double *t = out_arr(grid, 0, 1, 1, &nt), *s = out_arr(grid, 0, 1, 1, &ns);
    double *tt = out_arr(grid * nc, 0, 1, 1, &ntt), *q = out_arr(grid * nj, 0, 1, 1, &nq);
    finish(&tally[E_TIME_OPTIMAL], xj_time_optimal(r.p, w, nw, knots, nk, grid, lo, nlo, hi, nhi, vl, nv, ml, nm, pdur,
                                                   t, nt, s, ns, tt, ntt, q, nq));
}

/* ---- plants ---- */
static XjPlantOptions plant_options(XjJointStop *stops) {
    XjPlantOptions o;
    xj_plant_options_default(&o);
    if (chance(0.3)) o.cables = (int32_t)below(3);
    if (chance(0.2)) o.integrator = (int32_t)below(2);
    if (chance(0.2)) o.motor_friction = 1;
    if (chance(0.3)) o.f_max = uniform(50, 200);
    if (chance(0.03)) { o.cables = 7; call.faults |= B(XJ_ERR_INVALID); }
    if (chance(0.03)) { o.f_max = NAN; call.faults |= B(XJ_ERR_NON_FINITE) | B(XJ_ERR_INVALID); }
    if (chance(0.03)) { o.f_max = -1; call.faults |= B(XJ_ERR_INVALID); }
    if (chance(0.2)) {
        stops[0] = (XjJointStop){(uint32_t)below(6), -0.5, 0.5, 100, 1};
        o.joint_stops = stops;
        o.n_joint_stops = 1;
    }
    if (chance(0.02)) { o.joint_stops = NULL; o.n_joint_stops = 1; call.faults |= B(XJ_ERR_NULL); }
    return o;
}

static void plant_new(void) {
    /* a joint stop on a joint the robot does not have: XJ_ERR_INVALID */
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_NUMERICAL));
    call.also = B(XJ_ERR_INVALID); /* elastic cables for a robot without [elasticity], before the options' arrays */
    H r = handle_arg(K_ROBOT, 0);
    XjJointStop stops[1];
    XjPlantOptions o = plant_options(stops), *po = chance(0.03) ? NULL : &o;
    if (!po) call.faults |= B(XJ_ERR_NULL);
    XjPlant *p = (XjPlant *)foreign_stack, **out = out_ptr(&p);
    int status = xj_plant_new(r.p, po, out);
    if (out) null_on_error("xj_plant_new", status, p);
    finish(&tally[E_PLANT_NEW], status);
    if (status == XJ_OK && !r.s) fail("xj_plant_new", status, "XJ_OK for a robot that is not live");
    if (status == XJ_OK && r.s) {
        size_t nj = r.s->n_joints, nc = r.s->n_cables;
        Slot *s = record(K_PLANT, p); /* moves the slots: r.s is read before */
        if (s) {
            s->robot = r.p;
            s->n_joints = nj;
            s->n_cables = nc;
        }
    }
}

static void plant_call(int entry) {
    begin(CORE);
    H h = handle_arg(K_PLANT, 0);
    size_t nj = joints_of(h), nc = cables_of(h), n1, n2, n3, n4;
    int status;
    switch (entry) {
    case E_PLANT_WALL: {
        XjWall w = {uniform(-0.3, 0.3), chance(0.5) ? 1.0 : -1.0, uniform(1e3, 1e5), uniform(0, 100), uniform(0, 0.5)};
        XjWall *pw = chance(0.2) ? NULL : &w; /* NULL removes the wall */
        if (pw && chance(0.04)) { w.stiffness = INFINITY; call.faults |= B(XJ_ERR_NON_FINITE); }
        if (pw && chance(0.04)) { w.normal_sign = 0.5; call.faults |= B(XJ_ERR_INVALID); }
        status = xj_plant_set_wall(h.p, pw);
        break;
    }
    case E_PLANT_USER_FORCE: {
        double *f = in_arr(2, 0, -10, 10, 1, &n1);
        status = xj_plant_set_user_force(h.p, f, n1);
        break;
    }
    case E_PLANT_REST: {
        double *a = in_arr(nj, 0, -0.5, 0.5, 0, &n1);
        status = xj_plant_set_rest(h.p, a, n1);
        break;
    }
    case E_PLANT_COMMANDS: {
        double *t = in_arr(nc, 0, 0, 80, 0, &n1);
        int32_t clamped;
        status = xj_plant_set_commands(h.p, t, n1, chance(0.5) ? &clamped : NULL);
        break;
    }
    case E_PLANT_STEP: {
        double hh = scalar(1e-5, 1e-3);
        if (chance(0.02)) { hh = -1e-3; call.faults |= B(XJ_ERR_INVALID); }
        status = xj_plant_step(h.p, hh, 1 + below(10));
        break;
    }
    case E_PLANT_OBSERVE: {
        double *a = out_arr(nj, 0, 0, 1, &n1), *ad = out_arr(nj, 0, 0, 1, &n2);
        double *ee = out_arr(3, 0, 0, 1, &n3), *f = out_arr(2, 0, 0, 1, &n4);
        status = xj_plant_observe(h.p, a, n1, ad, n2, ee, n3, f, n4);
        break;
    }
    case E_PLANT_TENSIONS: {
        double *t = out_arr(nc, 0, 0, 1, &n1);
        status = xj_plant_tensions(h.p, t, n1);
        break;
    }
    case E_PLANT_ENCODERS: {
        double *b = out_arr(nj, 0, 0, 1, &n1), *m = out_arr(nc, 0, 0, 1, &n2);
        status = xj_plant_encoders(h.p, b, n1, m, n2);
        break;
    }
    default: {
        double *e = out_arr(nc, 0, 0, 1, &n1);
        status = xj_plant_elongations(h.p, e, n1);
        break;
    }
    }
    finish(&tally[entry], status);
}

/* ---- sensors ---- */
static void sensors_new(void) {
    begin(B(XJ_ERR_INVALID));
    H r = handle_arg(K_ROBOT, 0);
    XjSensorOptions o;
    xj_sensor_options_default(&o);
    if (chance(0.3)) o.joints = (int32_t)below(3);
    if (chance(0.2)) o.velocity_filter_hz = uniform(10, 100);
    if (chance(0.2)) o.force_noise = uniform(0, 1);
    if (chance(0.03)) { o.joints = 9; call.faults |= B(XJ_ERR_INVALID); }
    if (chance(0.03)) { o.joint_resolution = NAN; call.faults |= B(XJ_ERR_NON_FINITE); }
    XjSensorOptions *po = chance(0.03) ? NULL : &o;
    if (!po) call.faults |= B(XJ_ERR_NULL);
    double period = scalar(1e-4, 1e-2);
    XjSensors *s = (XjSensors *)foreign_stack, **out = out_ptr(&s);
    int status = xj_sensors_new(r.p, po, period, out);
    if (out) null_on_error("xj_sensors_new", status, s);
    finish(&tally[E_SENSORS_NEW], status);
    if (status == XJ_OK && r.s) {
        size_t nj = r.s->n_joints, nc = r.s->n_cables;
        Slot *slot = record(K_SENSORS, s);
        if (slot) {
            slot->robot = r.p;
            slot->n_joints = nj;
            slot->n_cables = nc;
            slot->m = (size_t)o.joints; /* the reading's source */
        }
    }
}

static void sensors_call(int entry) {
    begin(CORE);
    call.also = B(XJ_ERR_STATE); /* a chain measures a plant or raw readings, as its first sample did */
    H h = handle_arg(K_SENSORS, 0);
    size_t nj = joints_of(h), nc = cables_of(h), n1, n2, n3, n4, n5, n6;
    int status;
    if (entry == E_SENSORS_MEASURE) {
        H p = handle_arg(K_PLANT, 0);
        if (h.s && chance(0.85)) /* mostly a plant of the sensors' robot */
            for (size_t i = 0; i < n_slots; i++)
                if (slots[i].live && slots[i].kind == K_PLANT && slots[i].robot == h.s->robot) {
                    p = (H){slots[i].p, &slots[i]};
                    call.faults &= ~(B(XJ_ERR_NULL) | B(XJ_ERR_HANDLE)); /* the handle fault drawn is not used */
                    break;
                }
        /* the plant's sizes must be the sensors' (else XJ_ERR_SIZE, allowed) */
        if (p.s && h.s && (p.s->n_joints != nj || p.s->n_cables != nc)) {
            call.allowed |= B(XJ_ERR_INVALID);
            call.also |= B(XJ_ERR_INVALID);
        }
        double *c = in_arr(nc, 0, 0, 50, 0, &n1);
        double *a = out_arr(nj, 0, 0, 1, &n2), *ad = out_arr(nj, 0, 0, 1, &n3), *f = out_arr(2, 0, 0, 1, &n4);
        status = xj_sensors_measure(h.p, p.p, c, n1, a, n2, ad, n3, f, n4);
    } else if (entry == E_SENSORS_START) {
        double *a = in_arr(nj, 0, -0.4, 0.4, 0, &n1);
        status = xj_sensors_set_start(h.p, a, n1);
    } else if (entry == E_SENSORS_RESTART) {
        status = xj_sensors_restart(h.p);
    } else {
        size_t nr = h.s && h.s->m == XJ_JOINTS_MOTOR_ENCODERS ? nc : nj;
        double *r = in_arr(nr, 0, -0.5, 0.5, 0, &n1), *f = in_arr(2, 0, -3, 3, 1, &n2);
        double *c = in_arr(nc, 0, 0, 50, 0, &n3);
        double *a = out_arr(nj, 0, 0, 1, &n4), *ad = out_arr(nj, 0, 0, 1, &n5), *fo = out_arr(2, 0, 0, 1, &n6);
        status = xj_sensors_measure_raw(h.p, r, n1, f, n2, c, n3, a, n4, ad, n5, fo, n6);
    }
    finish(&tally[entry], status);
}

/* ---- trajectories and runs ---- */
static void trajectory_new(void) {
    begin(B(XJ_ERR_INVALID));
    /* dim is the length: no length is wrong but 0 */
    size_t n = below(7);
    double *start = keep(malloc((n ? n : 1) * sizeof(double)));
    for (size_t k = 0; k < n; k++) start[k] = any_value(-0.3, 0.3);
    if (n == 0) call.faults |= B(XJ_ERR_INVALID) | B(XJ_ERR_SIZE);
    if (n > 0 && chance(0.05)) {
        start[below(n)] = NAN;
        call.faults |= B(XJ_ERR_NON_FINITE);
    }
    if (chance(0.04)) {
        start = NULL;
        call.faults |= B(XJ_ERR_NULL);
    }
    XjTrajectory *t = (XjTrajectory *)foreign_stack, **out = out_ptr(&t);
    int status = xj_trajectory_new(start, n, out);
    if (out) null_on_error("xj_trajectory_new", status, t);
    finish(&tally[E_TRAJ_NEW], status);
    if (status == XJ_OK) {
        Slot *s = record(K_TRAJECTORY, t);
        if (s) s->dim = n;
    }
}

static void trajectory_call(int entry) {
    begin(B(XJ_ERR_INVALID));
    H h = handle_arg(K_TRAJECTORY, 0);
    size_t dim = h.s ? h.s->dim : 1 + below(4), n1;
    int status;
    if (entry == E_TRAJ_MOVE) {
        double *t = in_arr(dim, 0, -0.3, 0.3, 0, &n1);
        double d = scalar(0.01, 0.2);
        int32_t profile = (int32_t)below(2);
        if (chance(0.03)) { profile = 4; call.faults |= B(XJ_ERR_INVALID); }
        if (chance(0.02)) { d = -1; call.faults |= B(XJ_ERR_INVALID); }
        status = xj_trajectory_move_to(h.p, t, n1, d, profile);
    } else if (entry == E_TRAJ_PAUSE) {
        double d = scalar(0.0, 0.1);
        status = xj_trajectory_pause(h.p, d);
    } else if (entry == E_TRAJ_DURATION) {
        call.allowed = 0;
        double d, *pd = out_ptr(&d);
        status = xj_trajectory_duration(h.p, pd);
        if (status == XJ_OK && !(d >= 0 && isfinite(d))) fail("xj_trajectory_duration", status, "not a duration");
    } else {
        call.allowed = 0;
        double t = scalar(-0.1, 2.0);
        size_t n = chance(0.04) ? wrong_length(dim) : dim;
        if (n != dim) call.faults |= B(XJ_ERR_SIZE);
        double *q = out_same(n, 1), *qd = out_same(n, 1), *qdd = out_same(n, 1); /* dim: the one length */
        status = xj_trajectory_eval(h.p, t, q, qd, qdd, n);
    }
    finish(&tally[entry], status);
}

static void simulate(void) {
    begin(CORE | B(XJ_ERR_SIZE));
    H c = handle_arg(K_CONTROLLER, 0), r = robot_of(c), t = trajectory_of(sizes_of(c).n_reference);
    other_sizes(c, r);
    if (t.s && c.s && t.s->dim != c.s->sizes.n_reference) { /* a trajectory of other coordinates */
        call.allowed |= B(XJ_ERR_INVALID) | B(XJ_ERR_SIZE);
        call.also |= B(XJ_ERR_INVALID) | B(XJ_ERR_SIZE);
    }
    XjControllerSizes z = c.s ? c.s->sizes : sizes_of(c);
    size_t nj = joints_of(r), nf, na;
    double *fr = in_arr(z.n_force, 0, 0, 5, 1, &nf), *a0 = in_arr(nj, 0, -0.2, 0.2, 0, &na);
    XjSimOptions o;
    xj_sim_options_default(&o);
    o.duration = uniform(0.0, 0.03);
    o.substeps = 1 + below(5);
    if (chance(0.03)) { o.control_period = NAN; call.faults |= B(XJ_ERR_NON_FINITE); }
    if (chance(0.03)) { o.control_period = 0; call.faults |= B(XJ_ERR_INVALID); }
    if (chance(0.03)) { o.substeps = 0; call.faults |= B(XJ_ERR_INVALID); }
    XjWall w = {0.2, -1, 1e4, 10, 0.1};
    if (chance(0.2)) o.wall = &w;
    XjSimOptions *po = chance(0.03) ? NULL : &o;
    if (!po) call.faults |= B(XJ_ERR_NULL);
    XjRun *run = (XjRun *)foreign_stack, **out = out_ptr(&run);
    int status = xj_simulate(r.p, c.p, t.p, fr, nf, a0, na, po, out);
    if (out) null_on_error("xj_simulate", status, run);
    finish(&tally[E_SIMULATE], status);
    if (status == XJ_OK) record(K_RUN, run);
}

static const char *SERIES[] = {"t", "alpha", "alpha_dot", "ee", "tensions", "lambda", "min_cable", "no-such", "\xff"};

static void run_call(int entry) {
    begin(0);
    H h = handle_arg(K_RUN, 0);
    int status;
    if (entry == E_RUN_ROWS) {
        size_t rows, *pr = out_ptr(&rows), cap = below(40);
        int32_t stopped;
        double time;
        char *reason = cap ? keep(malloc(cap)) : NULL;
        status = xj_run_rows(h.p, pr, chance(0.5) ? &stopped : NULL, chance(0.5) ? &time : NULL, reason, cap);
        check_text("xj_run_rows", status, reason, cap);
    } else {
        size_t i = below(9);
        const char *name = chance(0.03) ? NULL : SERIES[i];
        if (!name) call.faults |= B(XJ_ERR_NULL);
        call.allowed = B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8);
        if (i >= 7) call.also = B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8); /* no such series: named before the buffer is checked */
        size_t width = 0, rows = 0;
        if (h.s) {
            xj_run_rows(h.p, &rows, NULL, NULL, NULL, 0);
            if (name) xj_run_width(h.p, name, &width);
        }
        if (entry == E_RUN_WIDTH) {
            size_t w, *pw = out_ptr(&w);
            status = xj_run_width(h.p, name, pw);
        } else {
            size_t n;
            double *o = out_arr(rows * width, 0, 0, 0, &n);
            if (!width && rows) call.allowed |= B(XJ_ERR_SIZE); /* no such series: its length is unknown */
            status = xj_run_series(h.p, name, o, n);
        }
    }
    finish(&tally[entry], status);
}

/* ---- spatial ---- */
static void srobot_from_preset(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8));
    const char *names[] = {"4j3c-spatial", "neck-6j4c-spatial", "4j3c-force", "nope"};
    const char *name = names[below(4)];
    XjSpatialRobot *r = (XjSpatialRobot *)foreign_stack, **out = out_ptr(&r);
    int status = xj_spatial_robot_from_preset(name, out);
    if (out) null_on_error("xj_spatial_robot_from_preset", status, r);
    finish(&tally[E_SROBOT_PRESET], status);
    if (status == XJ_OK) {
        Slot *s = record(K_SROBOT, r);
        if (s && xj_spatial_robot_sizes(r, &s->n_dof, &s->n_joints, &s->n_cables) != XJ_OK)
            fail("xj_spatial_robot_sizes", -1, "on a new spatial robot");
    }
}

static void srobot_from_toml(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8));
    const char *text = ROBOT_TOMLS[below(5)];
    XjSpatialRobot *r = (XjSpatialRobot *)foreign_stack, **out = out_ptr(&r);
    int status = xj_spatial_robot_from_toml(text, out);
    if (out) null_on_error("xj_spatial_robot_from_toml", status, r);
    finish(&tally[E_SROBOT_TOML], status);
    if (status == XJ_OK) xj_spatial_robot_free(r);
}

static size_t dof_of(H h) { return h.s ? h.s->n_dof : 1 + below(6); }

static void srobot_call(int entry) {
    begin(CORE);
    H h = handle_arg(K_SROBOT, 0);
    size_t nd = dof_of(h), nj = joints_of(h), nc = cables_of(h), n1, n2, n3, n4;
    int status;
    if (entry == E_SROBOT_SIZES) {
        call.allowed = 0;
        size_t a, b, c;
        size_t *pa = out_ptr(&a), *pb = out_ptr(&b), *pc = out_ptr(&c);
        status = xj_spatial_robot_sizes(h.p, pa, pb, pc);
    } else if (entry == E_SROBOT_EVALUATE) {
        double *q = in_arr(nd, 0, -0.5, 0.5, 0, &n1), *qd = in_arr(nd, 0, -1, 1, 0, &n2);
        double *ee = out_arr(3, 0, 0, 1, &n3), *m = out_arr(nd * nd, 0, 1, 1, &n4);
        status = xj_spatial_robot_evaluate(h.p, q, n1, qd, n2, ee, n3, m, n4);
    } else if (entry == E_SROBOT_FD) {
        double *q = in_arr(nd, 0, -0.5, 0.5, 0, &n1), *qd = in_arr(nd, 0, -1, 1, 0, &n2);
        double *t = in_arr(nc, 0, 0, 50, 0, &n3), tau = scalar(-1, 1), *o = out_arr(nd, 0, 0, 1, &n4);
        status = xj_spatial_robot_forward_dynamics(h.p, q, n1, qd, n2, t, n3, tau, o, n4);
    } else if (entry == E_SROBOT_REST) {
        double *o = out_arr(nj, 0, 0, 1, &n1);
        status = xj_spatial_robot_rest_pose(h.p, o, n1);
    } else {
        /* q and q_dot are advanced in place: inputs and outputs, not sentinel-checked */
        double *q = in_arr(nd, 0, -0.5, 0.5, 0, &n1), *qd = in_arr(nd, 0, -1, 1, 0, &n2);
        double *t = in_arr(nc, 0, 0, 50, 0, &n3), tau = scalar(-1, 1), hh = scalar(1e-5, 1e-3);
        status = xj_spatial_robot_rk4_step(h.p, q, n1, qd, n2, t, n3, tau, hh);
        if (status == XJ_OK)
            for (size_t k = 0; k < nd; k++)
                if (!isfinite(q[k]) || !isfinite(qd[k])) fail("xj_spatial_robot_rk4_step", status, "a non-finite state on success");
    }
    finish(&tally[entry], status);
}

static const char *SPATIAL_OUTPUTS[] = {"x,y,z", "psi,xl,yl", "x,y,z", "psi,xl,yl", "x,y", "x,y,w", "", "x,y,z,psi"};

static void sctrl_new(void) {
    begin(B(XJ_ERR_INVALID) | B(XJ_ERR_UTF8) | B(XJ_ERR_NON_FINITE));
    H r = handle_arg(K_SROBOT, 0);
    const char *law = chance(0.1) ? "admittance" : (chance(0.5) ? "pctc" : "task-ctc");
    const char *outputs = SPATIAL_OUTPUTS[below(8)];
    double omega = scalar(5, 15), f_min = scalar(5, 10), f_max = chance(0.3) ? INFINITY : uniform(60, 120);
    XjSpatialController *c = (XjSpatialController *)foreign_stack, **out = out_ptr(&c);
    int status = xj_spatial_controller_new(r.p, law, outputs, omega, f_min, f_max, out);
    if (out) null_on_error("xj_spatial_controller_new", status, c);
    if (call.faults & B(XJ_ERR_NON_FINITE)) call.faults |= B(XJ_ERR_INVALID); /* a NaN gain is an invalid setting */
    finish(&tally[E_SCTRL_NEW], status);
    if (status == XJ_OK && r.s) {
        size_t nd = r.s->n_dof, nc = r.s->n_cables;
        Slot *s = record(K_SCONTROLLER, c);
        if (s) {
            s->n_dof = nd;
            s->n_cables = nc;
            s->m = 1;
            for (const char *p = outputs; *p; p++) s->m += *p == ',';
        }
    }
}

static void sctrl_call(int entry) {
    begin(CORE);
    H h = handle_arg(K_SCONTROLLER, 0);
    size_t nd = dof_of(h), nc = cables_of(h), m = h.s ? h.s->m : 1 + below(3), n1, n2, n3, n6;
    int status;
    double *q = in_arr(nd, 0, -0.4, 0.4, 0, &n1), *qd = in_arr(nd, 0, -0.5, 0.5, 0, &n2);
    if (entry == E_SCTRL_STEP) {
        double *r = in_arr(m, 0, -0.2, 0.3, 0, &n3), *rd = in_same(n3, 0, 0), *rdd = in_same(n3, 0, 0);
        double dt = scalar(1e-4, 1e-2), tau, *ptau = out_ptr(&tau), *t = out_arr(nc, 0, 0, 1, &n6);
        status = xj_spatial_controller_step(h.p, q, n1, qd, n2, r, rd, rdd, n3, dt, t, n6, ptau);
    } else {
        double *v = out_arr(m, 0, 0, 1, &n3);
        status = xj_spatial_controller_task_values(h.p, q, n1, qd, n2, v, n3);
    }
    finish(&tally[entry], status);
}

/* ---- the driver ---- */
typedef struct {
    int entry;
    int weight;
} Weighted;

static void dispatch(int entry) {
    switch (entry) {
    case E_LAST_ERROR: thread_last_error(); break;
    case E_ABI_VERSION: abi_version(); break;
    case E_DISTRIBUTE: distribute(); break;
    case E_ROBOT_PRESET: robot_from_preset(); break;
    case E_ROBOT_TOML: robot_from_toml(); break;
    case E_ROBOT_CHAIN: robot_chain(); break;
    case E_ROBOT_SIZES: robot_sizes(); break;
    case E_ROBOT_EVALUATE: robot_evaluate(); break;
    case E_ROBOT_EE: case E_ROBOT_JACOBIAN: case E_ROBOT_Z: case E_ROBOT_MASS: case E_ROBOT_BIAS: robot_getter(entry); break;
    case E_ROBOT_EE_AT: robot_ee_at(); break;
    case E_ROBOT_EQUILIBRIUM: robot_equilibrium(); break;
    case E_ROBOT_FD: robot_fd(); break;
    case E_ROBOT_REST: robot_rest(); break;
    case E_CTRL_NEW: controller_new(); break;
    case E_CTRL_KIND: case E_CTRL_OUTPUTS: case E_CTRL_SIZES: case E_CTRL_RESET: controller_small(entry); break;
    case E_CTRL_STEP: controller_step(); break;
    case E_CTRL_GET_STATE: case E_CTRL_SET_STATE: controller_state(entry); break;
    case E_CTRL_DIAGNOSTICS: controller_diagnostics(); break;
    case E_CTRL_LINEARIZE_CF: controller_linearize_cf(); break;
    case E_CTRL_LINEARIZE: controller_linearize(); break;
    case E_STABILITY_MAP: stability_map(); break;
    case E_TIME_OPTIMAL: time_optimal(); break;
    case E_PLANT_NEW: plant_new(); break;
    case E_PLANT_WALL: case E_PLANT_USER_FORCE: case E_PLANT_REST: case E_PLANT_COMMANDS: case E_PLANT_STEP:
    case E_PLANT_OBSERVE: case E_PLANT_TENSIONS: case E_PLANT_ENCODERS: case E_PLANT_ELONGATIONS: plant_call(entry); break;
    case E_SENSORS_NEW: sensors_new(); break;
    case E_SENSORS_MEASURE: case E_SENSORS_START: case E_SENSORS_RESTART: case E_SENSORS_RAW: sensors_call(entry); break;
    case E_TRAJ_NEW: trajectory_new(); break;
    case E_TRAJ_MOVE: case E_TRAJ_PAUSE: case E_TRAJ_DURATION: case E_TRAJ_EVAL: trajectory_call(entry); break;
    case E_SIMULATE: simulate(); break;
    case E_RUN_ROWS: case E_RUN_WIDTH: case E_RUN_SERIES: run_call(entry); break;
    case E_SROBOT_PRESET: srobot_from_preset(); break;
    case E_SROBOT_TOML: srobot_from_toml(); break;
    case E_SROBOT_SIZES: case E_SROBOT_EVALUATE: case E_SROBOT_FD: case E_SROBOT_REST: case E_SROBOT_RK4: srobot_call(entry); break;
    case E_SCTRL_NEW: sctrl_new(); break;
    case E_SCTRL_STEP: case E_SCTRL_TASK_VALUES: sctrl_call(entry); break;
    default: {
        for (int k = 0; k < N_KINDS; k++) {
            if (entry == FREE_ENTRIES[k]) free_any(k, entry, FREES[k]);
            if (entry == LAST_ERROR_ENTRIES[k]) last_error_any(k);
        }
    }
    }
}

/* The weight of an entry point: the constructors often enough to keep handles of every kind
 * around, the slow calls (solvers, maps, runs) rarely. */
static int weight(int entry) {
    switch (entry) {
    case E_ROBOT_EQUILIBRIUM: case E_ROBOT_REST: case E_SIMULATE: case E_SROBOT_REST: return 2;
    case E_CTRL_LINEARIZE: case E_STABILITY_MAP: case E_TIME_OPTIMAL: case E_CTRL_LINEARIZE_CF: return 1;
    case E_ROBOT_PRESET: case E_ROBOT_CHAIN: case E_CTRL_NEW: case E_PLANT_NEW: case E_SENSORS_NEW: case E_TRAJ_NEW:
    case E_SROBOT_PRESET: case E_SCTRL_NEW: return 8;
    case E_ROBOT_FREE: case E_PLANT_FREE: case E_CTRL_FREE: case E_SENSORS_FREE: case E_TRAJ_FREE: case E_RUN_FREE:
    case E_SROBOT_FREE: case E_SCTRL_FREE: return 3;
    default: return 10;
    }
}

int main(int argc, char **argv) {
    long calls = argc > 1 ? atol(argv[1]) : 100000;
    rng_state = argc > 2 ? strtoull(argv[2], NULL, 10) : 1;
    uint64_t seed = rng_state;
    foreign_heap = malloc(256);
    int table[N_ENTRIES * 10], n_table = 0;
    for (int e = 0; e < N_ENTRIES; e++)
        for (int w = weight(e); w > 0; w--) table[n_table++] = e;
    while (total_calls < calls) {
        /* at most MAX_LIVE handles: free one first */
        if (count_live() >= MAX_LIVE) {
            Slot *s = random_slot(-1, 1);
            begin(0);
            int status = FREES[s->kind](s->p);
            finish(&tally[FREE_ENTRIES[s->kind]], status);
            if (status == XJ_OK) s->live = 0;
            else fail(tally[FREE_ENTRIES[s->kind]].name, status, "a live handle not freed");
            continue;
        }
        dispatch(table[below((size_t)n_table)]);
    }
    for (size_t i = 0; i < n_slots; i++)
        if (slots[i].live) FREES[slots[i].kind](slots[i].p);
    free(foreign_heap);

    printf("%-38s %8s %8s %7s %7s %7s %7s %7s %7s %7s %7s %7s\n", "entry point (fuzz_abi)", "calls", "ok", "NULL",
           "SIZE", "NONFIN", "INVALID", "NUMER", "INFEAS", "UTF8", "STATE", "HANDLE");
    int untried = 0;
    for (int e = 0; e < N_ENTRIES; e++) {
        Tally *t = &tally[e];
        printf("%-38s %8ld %8ld %7ld %7ld %7ld %7ld %7ld %7ld %7ld %7ld %7ld\n", t->name, t->calls, t->ok, t->by_code[1],
               t->by_code[2], t->by_code[3], t->by_code[4], t->by_code[5], t->by_code[6], t->by_code[7], t->by_code[8],
               t->by_code[10]);
        if (t->calls == 0) untried++;
    }
    if (untried) {
        fprintf(stderr, "FAIL: %d entry points never called\n", untried);
        failures++;
    }
    printf("fuzz_abi: seed %llu, %ld calls over %d entry points, %ld failures\n", (unsigned long long)seed, total_calls,
           N_ENTRIES, failures);
    return failures ? 1 : 0;
}
