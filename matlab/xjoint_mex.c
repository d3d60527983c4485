/* xjoint_mex: the MEX gateway of xjoint over its C ABI (crates/xjoint-c/include/xjoint.h), for
 * GNU Octave and MATLAB. One C source, built against the static library libxjoint_c.a:
 *
 *   Octave:  mkoctfile --mex -O2 -Icrates/xjoint-c/include matlab/xjoint_mex.c \
 *              target/release/libxjoint_c.a -lm -lpthread -ldl -o xjoint_mex.mex
 *            (`make matlab` adds the allocation counter below: -DXJOINT_MEX_COUNT_ALLOCATIONS
 *            and -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,--wrap=aligned_alloc)
 *   MATLAB:  mex -R2017b -O -Icrates/xjoint-c/include matlab/xjoint_mex.c \
 *              target/release/libxjoint_c.a -lm -lpthread -ldl -output xjoint_mex
 *
 * It uses only the MEX API common to both (mex.h, the mxArray functions of the separate
 * complex API), no Octave-only C++ API. The +xjoint package (matlab/+xjoint/) is its user
 * interface; the calls are xjoint_mex(COMMAND, ARGS...), COMMAND a text.
 *
 * Conventions: vectors come back as columns, matrices in MATLAB's (column-major) layout with
 * the shape the C ABI documents (J is 3 x n, Z is n x n_cables, ...), indices 1-based (joints,
 * metamodules, cables), SI units and radians. Handles are uint64 scalars; the C ABI keeps the
 * set of live handles, so a freed handle or a handle of another kind is an error
 * (xjoint:handle), never a crash. Every error is a MATLAB error with an identifier:
 *   xjoint:input       a wrong argument (type, size, NaN, a field, a file that cannot be read)
 *   xjoint:infeasible  no tensions within the bounds satisfy the equations
 *   xjoint:numerical   a computation failed (singular matrix, no convergence, divergence)
 *   xjoint:state       a call before the one it depends on
 *   xjoint:handle      not a live handle (freed already) or a handle of another kind
 *   xjoint:internal    a caught Rust panic (a bug: please report it)
 * and the message of the core (its field and reason). */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "mex.h"
#include "xjoint.h"

#define MSG 600

/* ---- the allocation counter (the Octave build of the Makefile and of build_mex.m) ----
 * Built with -DXJOINT_MEX_COUNT_ALLOCATIONS and linked with
 *   -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,--wrap=aligned_alloc
 * the C ABI's calls to the C allocator (libxjoint_c.a's: Rust's allocator calls these) go
 * through the counters below; `xjoint_mex('allocations')` reads them. The gateway's own
 * memory (mxMalloc, the result arrays) is MATLAB's / Octave's, not counted. */
#ifdef XJOINT_MEX_COUNT_ALLOCATIONS
static uint64_t allocations;
void *__real_malloc(size_t size);
void *__real_calloc(size_t count, size_t size);
void *__real_realloc(void *p, size_t size);
int __real_posix_memalign(void **p, size_t align, size_t size);
void *__real_aligned_alloc(size_t align, size_t size);
void *__wrap_malloc(size_t size);
void *__wrap_calloc(size_t count, size_t size);
void *__wrap_realloc(void *p, size_t size);
int __wrap_posix_memalign(void **p, size_t align, size_t size);
void *__wrap_aligned_alloc(size_t align, size_t size);
void *__wrap_malloc(size_t size) {
    __atomic_fetch_add(&allocations, 1, __ATOMIC_RELAXED); /* the stability map allocates from its threads */
    return __real_malloc(size);
}
void *__wrap_calloc(size_t count, size_t size) {
    __atomic_fetch_add(&allocations, 1, __ATOMIC_RELAXED); /* the stability map allocates from its threads */
    return __real_calloc(count, size);
}
void *__wrap_realloc(void *p, size_t size) {
    __atomic_fetch_add(&allocations, 1, __ATOMIC_RELAXED); /* the stability map allocates from its threads */
    return __real_realloc(p, size);
}
int __wrap_posix_memalign(void **p, size_t align, size_t size) {
    __atomic_fetch_add(&allocations, 1, __ATOMIC_RELAXED); /* the stability map allocates from its threads */
    return __real_posix_memalign(p, align, size);
}
void *__wrap_aligned_alloc(size_t align, size_t size) {
    __atomic_fetch_add(&allocations, 1, __ATOMIC_RELAXED); /* the stability map allocates from its threads */
    return __real_aligned_alloc(align, size);
}
#endif

/* ---- errors ---- */

static const char *status_id(int status) {
    switch (status) {
        case XJ_ERR_INFEASIBLE: return "xjoint:infeasible";
        case XJ_ERR_NUMERICAL: return "xjoint:numerical";
        case XJ_ERR_STATE: return "xjoint:state";
        case XJ_ERR_HANDLE: return "xjoint:handle";
        case XJ_ERR_PANIC: return "xjoint:internal";
        default: return "xjoint:input";
    }
}

static int is_word_char(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }
static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* The C ABI's message with its indices counted from 1, as MATLAB counts: "alpha[1]" (the
 * core's 0-based element) becomes "alpha(2)", "cable 0" becomes "cable 1". */
static void one_based(const char *in, char *out, size_t cap) {
    size_t o = 0;
    for (size_t i = 0; in[i] && o + 24 < cap;) {
        size_t j = i;
        int bracket = in[i] == '[' && i > 0 && is_word_char(in[i - 1]);
        int cable = !strncmp(in + i, "cable ", 6) && (i == 0 || !is_word_char(in[i - 1]));
        if (bracket || cable) {
            j = i + (bracket ? 1 : 6);
            size_t k = j;
            unsigned long long v = 0;
            while (is_digit(in[k]) && k - j < 9) v = 10 * v + (unsigned long long)(in[k++] - '0');
            int whole = k > j && (bracket ? in[k] == ']' : !is_digit(in[k]) && in[k] != '.');
            if (whole) {
                o += (size_t)snprintf(out + o, cap - o, bracket ? "(%llu)" : "cable %llu", v + 1);
                i = bracket ? k + 1 : k;
                continue;
            }
        }
        out[o++] = in[i++];
    }
    out[o] = 0;
}

/* Raises the error of a failed call (the thread's last error message), with `what` first. */
static void check(int status, const char *what) {
    if (status == XJ_OK) return;
    char raw[512], msg[600];
    if (xj_last_error(raw, sizeof raw) != XJ_OK) snprintf(raw, sizeof raw, "status %d", status);
    one_based(raw, msg, sizeof msg);
    mexErrMsgIdAndTxt(status_id(status), "%s: %s", what, msg);
}

static void input_error(const char *what, const char *reason) {
    mexErrMsgIdAndTxt("xjoint:input", "%s: %s", what, reason);
}

/* ---- arguments ---- */

static int nargs;
static const mxArray **args;
static const char *command;

static const mxArray *arg(int k, const char *what) {
    if (k >= nargs) {
        char reason[200];
        snprintf(reason, sizeof reason, "missing (%s takes more arguments)", command);
        input_error(what, reason);
    }
    return args[k];
}

static int is_real_double(const mxArray *a) {
    return mxIsDouble(a) && !mxIsComplex(a) && !mxIsSparse(a);
}

/* A real double array (any shape; NaN is the C ABI's to refuse); its length into *len. */
static const double *doubles(const mxArray *a, const char *what, size_t *len) {
    if (!is_real_double(a)) input_error(what, "expected a real double array");
    *len = mxGetNumberOfElements(a);
    /* an empty array is (NULL, 0): an optional input left out */
    return *len ? mxGetPr(a) : NULL;
}

static const double *doubles_arg(int k, const char *what, size_t *len) { return doubles(arg(k, what), what, len); }

/* An optional argument: absent or [] is (NULL, 0). */
static const double *optional_arg(int k, const char *what, size_t *len) {
    *len = 0;
    if (k >= nargs) return NULL;
    return doubles(args[k], what, len);
}

static double scalar(const mxArray *a, const char *what) {
    if (!is_real_double(a) || mxGetNumberOfElements(a) != 1) input_error(what, "expected a real double scalar");
    return mxGetPr(a)[0];
}

static double scalar_arg(int k, const char *what) { return scalar(arg(k, what), what); }

/* A count: a finite, non-negative whole number. */
static size_t count(const mxArray *a, const char *what) {
    double v = scalar(a, what);
    if (!isfinite(v) || v < 0 || v != floor(v) || v > 1e15) input_error(what, "expected a whole number >= 0");
    return (size_t)v;
}

static char *text(const mxArray *a, const char *what) {
    if (!mxIsChar(a)) input_error(what, "expected a text (char row vector or string scalar as char)");
    char *s = mxArrayToString(a);
    if (!s) input_error(what, "could not be read as text");
    return s;
}

static char *text_arg(int k, const char *what) { return text(arg(k, what), what); }

/* A handle: a uint64 scalar made by this gateway. The C ABI checks that it is live. */
static void *handle_arg(int k, const char *what) {
    const mxArray *a = arg(k, what);
    if (mxGetClassID(a) != mxUINT64_CLASS || mxGetNumberOfElements(a) != 1 || mxIsComplex(a))
        input_error(what, "expected a handle (a uint64 scalar made by xjoint_mex)");
    uint64_t v = *(const uint64_t *)mxGetData(a);
    if (v == 0) mexErrMsgIdAndTxt("xjoint:handle", "%s: a freed handle (deleted)", what);
    return (void *)(uintptr_t)v;
}

/* ---- results ---- */

static mxArray *handle_out(const void *h) {
    mxArray *a = mxCreateNumericMatrix(1, 1, mxUINT64_CLASS, mxREAL);
    *(uint64_t *)mxGetData(a) = (uint64_t)(uintptr_t)h;
    return a;
}

static mxArray *column(const double *v, size_t n) {
    mxArray *a = mxCreateDoubleMatrix(n, 1, mxREAL);
    if (n) memcpy(mxGetPr(a), v, n * sizeof *v);
    return a;
}

static mxArray *real(double v) { return mxCreateDoubleScalar(v); }

/* A rows x cols matrix from its row-major values. */
static mxArray *from_row_major(const double *v, size_t rows, size_t cols) {
    mxArray *a = mxCreateDoubleMatrix(rows, cols, mxREAL);
    double *p = mxGetPr(a);
    for (size_t i = 0; i < rows; i++)
        for (size_t j = 0; j < cols; j++) p[i + j * rows] = v[i * cols + j];
    return a;
}

/* A column-major MATLAB matrix as row-major values (into mxMalloc'd memory). */
static double *to_row_major(const mxArray *a, const char *what, size_t *rows, size_t *cols) {
    if (!is_real_double(a) || mxGetNumberOfDimensions(a) != 2) input_error(what, "expected a real double matrix");
    *rows = mxGetM(a);
    *cols = mxGetN(a);
    const double *p = mxGetPr(a);
    double *v = mxMalloc((*rows * *cols + 1) * sizeof *v);
    for (size_t i = 0; i < *rows; i++)
        for (size_t j = 0; j < *cols; j++) v[i * *cols + j] = p[i + j * *rows];
    return v;
}

static void want_outputs(int nlhs, int most) {
    if (nlhs > most) {
        char reason[120];
        snprintf(reason, sizeof reason, "returns at most %d value(s), %d asked", most, nlhs);
        input_error(command, reason);
    }
}

/* ---- robots ---- */

static void robot_sizes(XjRobot *r, size_t *n, size_t *nc) {
    size_t no;
    check(xj_robot_sizes(r, n, nc, &no), "robot");
}

/* The text of a file (mxMalloc'd, NUL-terminated), or an xjoint:input error naming it. */
static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) mexErrMsgIdAndTxt("xjoint:input", "file: cannot open '%s' (%s)", path, strerror(errno));
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 4096 + 1 > cap) {
            cap = 2 * cap + 8192;
            if (cap > ((size_t)64 << 20)) {
                fclose(f);
                mexErrMsgIdAndTxt("xjoint:input", "file: '%s' is larger than 64 MB", path);
            }
            buf = mxRealloc(buf, cap);
        }
        size_t got = fread(buf + len, 1, 4096, f);
        len += got;
        if (got < 4096) break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) mexErrMsgIdAndTxt("xjoint:input", "file: cannot read '%s'", path);
    buf[len] = 0;
    if (strlen(buf) != len) mexErrMsgIdAndTxt("xjoint:input", "file: '%s' contains a NUL byte (not a text file)", path);
    return buf;
}

static void cmd_robot_preset(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = NULL;
    check(xj_robot_from_preset(text_arg(1, "name"), &r), "preset");
    plhs[0] = handle_out(r);
}

static void cmd_robot_file(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    char *path = text_arg(1, "path");
    char *toml = read_file(path);
    XjRobot *r = NULL;
    check(xj_robot_from_toml(toml, &r), path);
    plhs[0] = handle_out(r);
}

static void cmd_robot_toml(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = NULL;
    check(xj_robot_from_toml(text_arg(1, "toml"), &r), "toml");
    plhs[0] = handle_out(r);
}

static void cmd_robot_chain(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = NULL;
    check(xj_robot_chain(count(arg(1, "n_joints"), "n_joints"), count(arg(2, "n_cables"), "n_cables"), &r), "chain");
    plhs[0] = handle_out(r);
}

static void cmd_robot_free(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    check(xj_robot_free(handle_arg(1, "robot")), "robot");
}

static void cmd_robot_sizes(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 2);
    size_t n, nc;
    robot_sizes(handle_arg(1, "robot"), &n, &nc);
    plhs[0] = real((double)n);
    if (nlhs > 1) plhs[1] = real((double)nc);
}

static void cmd_robot_evaluate(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = handle_arg(1, "robot");
    size_t n, nc, la, lad;
    robot_sizes(r, &n, &nc);
    const double *a = doubles_arg(2, "alpha", &la);
    const double *ad = optional_arg(3, "alpha_dot", &lad);
    double *zeros = NULL;
    if (!ad) {
        zeros = mxCalloc(n + 1, sizeof *zeros);
        ad = zeros;
        lad = n;
    }
    check(xj_robot_evaluate(r, a, la, ad, lad), "evaluate");
    double *buf = mxMalloc((3 * n + n * nc + n * n + n + 3) * sizeof *buf);
    const char *names[] = {"ee", "J", "Z", "M", "d"};
    mxArray *s = mxCreateStructMatrix(1, 1, 5, names);
    check(xj_robot_end_effector(r, buf, 3), "end_effector");
    mxSetField(s, 0, "ee", column(buf, 3));
    check(xj_robot_jacobian(r, buf, 3 * n), "jacobian");
    mxSetField(s, 0, "J", from_row_major(buf, 3, n));
    check(xj_robot_cable_matrix(r, buf, n * nc), "cable_matrix");
    mxSetField(s, 0, "Z", from_row_major(buf, n, nc));
    check(xj_robot_mass_matrix(r, buf, n * n), "mass_matrix");
    mxSetField(s, 0, "M", from_row_major(buf, n, n));
    check(xj_robot_bias(r, buf, n), "bias");
    mxSetField(s, 0, "d", column(buf, n));
    plhs[0] = s;
}

static void cmd_end_effector(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = handle_arg(1, "robot");
    size_t la;
    const double *a = doubles_arg(2, "alpha", &la);
    plhs[0] = mxCreateDoubleMatrix(3, 1, mxREAL);
    check(xj_robot_end_effector_at(r, a, la, mxGetPr(plhs[0]), 3), "end_effector");
}

static void cmd_forward_dynamics(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = handle_arg(1, "robot");
    size_t n, nc, la, lad, lf, le;
    robot_sizes(r, &n, &nc);
    const double *a = doubles_arg(2, "alpha", &la);
    const double *ad = doubles_arg(3, "alpha_dot", &lad);
    const double *f = doubles_arg(4, "tensions", &lf);
    const double *fe = optional_arg(5, "f_ext", &le);
    plhs[0] = mxCreateDoubleMatrix(n, 1, mxREAL);
    check(xj_robot_forward_dynamics(r, a, la, ad, lad, f, lf, fe, le, mxGetPr(plhs[0]), n), "forward_dynamics");
}

static void cmd_rest_pose(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 2);
    XjRobot *r = handle_arg(1, "robot");
    size_t n, nc, ls;
    robot_sizes(r, &n, &nc);
    const double *start = optional_arg(2, "start", &ls);
    double residual = 0.0;
    plhs[0] = mxCreateDoubleMatrix(n, 1, mxREAL);
    check(xj_robot_rest_pose(r, start, ls, mxGetPr(plhs[0]), n, &residual), "rest_pose");
    if (nlhs > 1) plhs[1] = real(residual);
}

/* equilibrium(robot, kinds, indices, values, f_min, f_ext, start): kinds are XjTargetKind
 * codes, indices 1-based (joint or metamodule; ignored for x, y, gamma). */
static void cmd_equilibrium(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = handle_arg(1, "robot");
    size_t n, nc, lk, li, lv, le, ls;
    robot_sizes(r, &n, &nc);
    const double *kinds = doubles_arg(2, "target kinds", &lk);
    const double *indices = doubles_arg(3, "target indices", &li);
    const double *values = doubles_arg(4, "target values", &lv);
    if (lk != lv || li != lv) input_error("target", "kinds, indices and values differ in length");
    double f_min = scalar_arg(5, "f_min");
    const double *fe = optional_arg(6, "f_ext", &le);
    const double *start = optional_arg(7, "start", &ls);
    XjTarget *targets = mxMalloc((lv + 1) * sizeof *targets);
    for (size_t k = 0; k < lv; k++) {
        if (!(kinds[k] >= 0 && kinds[k] <= 4 && kinds[k] == floor(kinds[k])))
            input_error("target", "a kind must be an XjTargetKind code (0 x, 1 y, 2 gamma, 3 joint, 4 reduced angle)");
        if (!(indices[k] >= 0 && indices[k] <= 1e6 && indices[k] == floor(indices[k])))
            input_error("target", "an index must be a whole number >= 1");
        targets[k].kind = (int32_t)kinds[k];
        targets[k].index = indices[k] >= 1 ? (uint32_t)(indices[k] - 1) : 0;
        targets[k].value = values[k];
    }
    double *alpha = mxMalloc((n + nc) * sizeof *alpha), *tensions = alpha + n, residual;
    uint32_t min_cable;
    check(xj_robot_equilibrium(r, targets, lv, f_min, fe, le, start, ls, alpha, n, tensions, nc, &min_cable, &residual),
          "equilibrium");
    const char *names[] = {"alpha", "tensions", "min_cable", "residual"};
    mxArray *s = mxCreateStructMatrix(1, 1, 4, names);
    mxSetField(s, 0, "alpha", column(alpha, n));
    mxSetField(s, 0, "tensions", column(tensions, nc));
    mxSetField(s, 0, "min_cable", real((double)min_cable + 1.0));
    mxSetField(s, 0, "residual", real(residual));
    plhs[0] = s;
}

/* distribute_tensions(A, gamma, lower, upper, saturate, method) */
static void cmd_distribute_tensions(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    size_t rows, cols, lg, ll, lu;
    double *a = to_row_major(arg(1, "A"), "A", &rows, &cols);
    const double *gamma = doubles_arg(2, "gamma", &lg);
    const double *lower = doubles_arg(3, "lower", &ll);
    const double *upper = optional_arg(4, "upper", &lu);
    int saturate = nargs > 5 ? scalar_arg(5, "saturate") != 0.0 : 0;
    int method = 0;
    if (nargs > 6) {
        char *m = text_arg(6, "method");
        if (!strcmp(m, "auto")) method = XJ_TDA_AUTO;
        else if (!strcmp(m, "closed-form")) method = XJ_TDA_CLOSED_FORM;
        else if (!strcmp(m, "qp")) method = XJ_TDA_QP;
        else input_error("method", "expected 'auto', 'closed-form' or 'qp'");
    }
    double lambda;
    int32_t min_cable;
    mxArray *f = mxCreateDoubleMatrix(cols, 1, mxREAL);
    check(xj_distribute_tensions(a, rows * cols, rows, cols, gamma, lg, lower, ll, upper, lu, saturate, method, mxGetPr(f), cols,
                                 &lambda, &min_cable),
          "distribute_tensions");
    const char *names[] = {"tensions", "lambda", "min_cable"};
    mxArray *s = mxCreateStructMatrix(1, 1, 3, names);
    mxSetField(s, 0, "tensions", f);
    mxSetField(s, 0, "lambda", real(lambda));
    mxSetField(s, 0, "min_cable", real((double)min_cable + 1.0));
    plhs[0] = s;
}

/* ---- controllers ---- */

static const char *kind_name(int32_t kind) {
    static const char *names[] = {"task-ctc", "pctc", "phfmc", "admittance", "contact-supervisor", "joint-ctc"};
    return kind >= 0 && kind < 6 ? names[kind] : "unknown";
}

static void cmd_controller_toml(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = NULL;
    check(xj_controller_from_toml(handle_arg(1, "robot"), text_arg(2, "settings"), &c), "controller");
    plhs[0] = handle_out(c);
}

static void cmd_controller_file(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 2);
    XjRobot *r = NULL;
    XjController *c = NULL;
    char *path = text_arg(1, "path");
    FILE *f = fopen(path, "rb");
    if (!f) mexErrMsgIdAndTxt("xjoint:input", "file: cannot open '%s' (%s)", path, strerror(errno));
    fclose(f);
    check(xj_controller_from_file(path, &r, &c), path);
    plhs[0] = handle_out(c);
    if (nlhs > 1) plhs[1] = handle_out(r);
    else xj_robot_free(r);
}

static void cmd_controller_free(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    check(xj_controller_free(handle_arg(1, "controller")), "controller");
}

static void cmd_controller_info(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = handle_arg(1, "controller");
    XjControllerSizes z;
    int32_t kind;
    char outputs[16];
    check(xj_controller_sizes(c, &z), "controller");
    check(xj_controller_kind(c, &kind), "controller");
    check(xj_controller_outputs(c, outputs, sizeof outputs), "controller");
    const char *names[] = {"kind", "outputs", "n_joints", "n_cables", "n_reference", "n_force", "n_state"};
    mxArray *s = mxCreateStructMatrix(1, 1, 7, names);
    mxSetField(s, 0, "kind", mxCreateString(kind_name(kind)));
    mxSetField(s, 0, "outputs", mxCreateString(outputs));
    mxSetField(s, 0, "n_joints", real((double)z.n_joints));
    mxSetField(s, 0, "n_cables", real((double)z.n_cables));
    mxSetField(s, 0, "n_reference", real((double)z.n_reference));
    mxSetField(s, 0, "n_force", real((double)z.n_force));
    mxSetField(s, 0, "n_state", real((double)z.n_state));
    plhs[0] = s;
}

/* step(ctrl, alpha, alpha_dot, q, q_dot, q_ddot, f_ext, f_desired, dt): the tensions. The only
 * allocation is the result's array; the C ABI's step allocates nothing. */
static void cmd_step(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = handle_arg(1, "controller");
    size_t la, lad, lq, lqd, lqdd, le, lfd;
    const double *a = doubles_arg(2, "alpha", &la);
    const double *ad = doubles_arg(3, "alpha_dot", &lad);
    const double *q = doubles_arg(4, "q", &lq);
    const double *qd = doubles_arg(5, "q_dot", &lqd);
    const double *qdd = doubles_arg(6, "q_ddot", &lqdd);
    const double *fe = optional_arg(7, "f_ext", &le);
    const double *fd = optional_arg(8, "f_desired", &lfd);
    double dt = scalar_arg(9, "dt");
    if (lqd != lq || lqdd != lq) input_error("q_dot, q_ddot", "must have as many values as q");
    XjControllerSizes z;
    check(xj_controller_sizes(c, &z), "controller");
    plhs[0] = mxCreateDoubleMatrix(z.n_cables, 1, mxREAL);
    check(xj_controller_step(c, a, la, ad, lad, fe, le, q, qd, qdd, lq, fd, lfd, dt, mxGetPr(plhs[0]), z.n_cables), "step");
}

static void cmd_reset(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    check(xj_controller_reset(handle_arg(1, "controller")), "reset");
}

static void cmd_get_state(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = handle_arg(1, "controller");
    XjControllerSizes z;
    check(xj_controller_sizes(c, &z), "controller");
    plhs[0] = mxCreateDoubleMatrix(z.n_state, 1, mxREAL);
    double dummy;
    check(xj_controller_get_state(c, z.n_state ? mxGetPr(plhs[0]) : &dummy, z.n_state), "state");
}

static void cmd_set_state(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    size_t len;
    const double *s = doubles_arg(2, "state", &len);
    double dummy = 0.0;
    check(xj_controller_set_state(handle_arg(1, "controller"), s ? s : &dummy, len), "state");
}

static void cmd_diagnostics(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = handle_arg(1, "controller");
    XjControllerSizes z;
    check(xj_controller_sizes(c, &z), "controller");
    double *g = mxMalloc((z.max_gamma + z.max_w + 1) * sizeof *g), *w = g + z.max_gamma;
    uint8_t *sat = mxMalloc(z.n_cables + 1);
    XjDiagnostics d;
    check(xj_controller_diagnostics(c, &d, g, z.max_gamma, w, z.max_w, sat, z.n_cables), "diagnostics");
    const char *names[] = {"lambda", "min_cable", "in_contact", "saturated", "gamma", "w"};
    mxArray *s = mxCreateStructMatrix(1, 1, 6, names);
    mxSetField(s, 0, "lambda", real(d.lambda));
    mxSetField(s, 0, "min_cable", real(d.min_cable >= 0 ? (double)d.min_cable + 1.0 : 0.0));
    mxSetField(s, 0, "in_contact", mxCreateLogicalScalar(d.in_contact != 0));
    mxArray *flags = mxCreateLogicalMatrix(z.n_cables, 1);
    for (size_t j = 0; j < z.n_cables; j++) mxGetLogicals(flags)[j] = sat[j] != 0;
    mxSetField(s, 0, "saturated", flags);
    mxSetField(s, 0, "gamma", column(g, d.n_gamma));
    mxSetField(s, 0, "w", column(w, d.n_w));
    plhs[0] = s;
}

/* linearize(ctrl, robot, alpha0, state0, q, q_dot, q_ddot, f_desired, f_ext, eps): A */
static void cmd_linearize(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = handle_arg(1, "controller");
    XjRobot *r = handle_arg(2, "robot");
    size_t la, ls, lq, lqd, lqdd, lfd, le, n, nc;
    const double *a = doubles_arg(3, "alpha0", &la);
    const double *s = optional_arg(4, "state0", &ls);
    const double *q = doubles_arg(5, "q", &lq);
    const double *qd = doubles_arg(6, "q_dot", &lqd);
    const double *qdd = doubles_arg(7, "q_ddot", &lqdd);
    const double *fd = optional_arg(8, "f_desired", &lfd);
    const double *fe = optional_arg(9, "f_ext", &le);
    double eps = scalar_arg(10, "eps");
    if (lqd != lq || lqdd != lq) input_error("q_dot, q_ddot", "must have as many values as q");
    XjControllerSizes z;
    check(xj_controller_sizes(c, &z), "controller");
    robot_sizes(r, &n, &nc);
    double dummy = 0.0;
    size_t nx = 2 * n + z.n_state;
    double *buf = mxMalloc((nx * nx + 1) * sizeof *buf);
    check(xj_controller_linearize(c, r, a, la, s ? s : &dummy, ls, q, qd, qdd, lq, fd, lfd, fe, le, eps, buf, nx * nx), "linearize");
    plhs[0] = from_row_major(buf, nx, nx);
}

static void cmd_linearize_closed_form(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjController *c = handle_arg(1, "controller");
    XjRobot *r = handle_arg(2, "robot");
    size_t la, lf, n, nc;
    const double *a = doubles_arg(3, "alpha0", &la);
    const double *f = doubles_arg(4, "tensions0", &lf);
    XjControllerSizes z;
    check(xj_controller_sizes(c, &z), "controller");
    robot_sizes(r, &n, &nc);
    size_t nx = 2 * n + z.n_state;
    double *buf = mxMalloc((nx * nx + 1) * sizeof *buf);
    check(xj_controller_linearize_closed_form(c, r, a, la, f, lf, buf, nx * nx), "linearize_closed_form");
    plhs[0] = from_row_major(buf, nx, nx);
}

/* An array of the grid's shape (row-major in the ABI, the last axis fastest) in MATLAB's layout
 * (A(i, j, ...) the point of axis values i, j, ...), `inner` values per point as the last dimension. */
static mxArray *grid_array(const double *v, const size_t *lengths, size_t n_axes, size_t inner) {
    mwSize dims[8] = {0};
    size_t nd = 0, points = 1;
    for (size_t k = 0; k < n_axes; k++) {
        dims[nd++] = lengths[k];
        points *= lengths[k];
    }
    if (inner > 1) dims[nd++] = inner;
    if (nd == 1) dims[nd++] = 1;
    mxArray *a = mxCreateNumericArray(nd, dims, mxDOUBLE_CLASS, mxREAL);
    double *p = mxGetPr(a);
    for (size_t r = 0; r < points; r++) {
        /* the multi-index of the row-major point r, then its column-major position */
        size_t rest = r, col = 0, stride = 1, idx[8];
        for (size_t k = n_axes; k-- > 0;) {
            idx[k] = rest % lengths[k];
            rest /= lengths[k];
        }
        for (size_t k = 0; k < n_axes; k++) {
            col += idx[k] * stride;
            stride *= lengths[k];
        }
        for (size_t i = 0; i < inner; i++) p[col + i * points] = v[r * inner + i];
    }
    return a;
}

/* The number of points of the first `k` axes (each checked <= 10^7 points on the way). */
static size_t points_of(const size_t *lengths, size_t k) {
    size_t p = 1;
    for (size_t i = 0; i < k; i++) p *= lengths[i];
    return p;
}

/* stability_map(robot, ctrl, axes (cell of vectors), f_min, threads, closed_form, structural_zeros) */
static void cmd_stability_map(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = handle_arg(1, "robot");
    XjController *c = handle_arg(2, "controller");
    const mxArray *axes = arg(3, "axes");
    if (!mxIsCell(axes)) input_error("axes", "expected a cell array of vectors (one per metamodule) [rad]");
    size_t n_axes = mxGetNumberOfElements(axes), total = 0, n, nc;
    if (n_axes == 0 || n_axes > 6) input_error("axes", "expected 1 to 6 axes");
    size_t lengths[8];
    for (size_t k = 0; k < n_axes; k++) {
        const mxArray *ax = mxGetCell(axes, k);
        if (!ax || !is_real_double(ax) || mxGetNumberOfElements(ax) == 0) input_error("axes", "each axis must be a non-empty real double vector");
        lengths[k] = mxGetNumberOfElements(ax);
        total += lengths[k];
        if (lengths[k] > 10000000 || (k > 0 && points_of(lengths, k) * lengths[k] > 10000000))
            input_error("axes", "more than 10^7 grid points");
    }
    double *values = mxMalloc((total + 1) * sizeof *values);
    size_t at = 0, points = 1;
    for (size_t k = 0; k < n_axes; k++) {
        memcpy(values + at, mxGetPr(mxGetCell(axes, k)), lengths[k] * sizeof *values);
        at += lengths[k];
        points *= lengths[k];
    }
    double f_min = nargs > 4 ? scalar_arg(4, "f_min") : 10.0;
    size_t threads = nargs > 5 ? count(args[5], "threads") : 0;
    if (threads > 1024) input_error("threads", "expected 0 (every core) to 1024 worker threads");
    int closed_form = nargs > 6 ? scalar_arg(6, "closed_form") != 0.0 : 1;
    size_t zeros = nargs > 7 ? count(args[7], "structural_zeros") : 0;
    robot_sizes(r, &n, &nc);
    double *max_real = mxMalloc((points * (3 + n) + 1) * sizeof *max_real), *det = max_real + points, *alpha = det + points,
           *flags = alpha + points * n;
    uint8_t *feasible = mxMalloc(2 * points + 1), *status = feasible + points;
    check(xj_stability_map(r, c, values, total, lengths, n_axes, f_min, threads, closed_form, zeros, max_real, feasible, det, status,
                           points, alpha, points * n),
          "stability_map");
    const char *names[] = {"max_real", "feasible", "det_jc", "status", "alpha"};
    mxArray *s = mxCreateStructMatrix(1, 1, 5, names);
    mxSetField(s, 0, "max_real", grid_array(max_real, lengths, n_axes, 1));
    for (size_t k = 0; k < points; k++) flags[k] = feasible[k];
    mxArray *fa = grid_array(flags, lengths, n_axes, 1);
    mxArray *fl = mxCreateLogicalArray(mxGetNumberOfDimensions(fa), mxGetDimensions(fa));
    for (size_t k = 0; k < points; k++) mxGetLogicals(fl)[k] = mxGetPr(fa)[k] != 0.0;
    mxDestroyArray(fa);
    mxSetField(s, 0, "feasible", fl);
    mxSetField(s, 0, "det_jc", grid_array(det, lengths, n_axes, 1));
    for (size_t k = 0; k < points; k++) flags[k] = status[k];
    mxSetField(s, 0, "status", grid_array(flags, lengths, n_axes, 1));
    mxSetField(s, 0, "alpha", grid_array(alpha, lengths, n_axes, n));
    plhs[0] = s;
}

/* ---- trajectories ---- */

static void cmd_trajectory_new(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    size_t len;
    const double *start = doubles_arg(1, "start", &len);
    XjTrajectory *t = NULL;
    check(xj_trajectory_new(start, len, &t), "trajectory");
    plhs[0] = handle_out(t);
}

static void cmd_trajectory_free(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    check(xj_trajectory_free(handle_arg(1, "trajectory")), "trajectory");
}

static void cmd_trajectory_move(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    size_t len;
    XjTrajectory *t = handle_arg(1, "trajectory");
    const double *target = doubles_arg(2, "to", &len);
    double duration = scalar_arg(3, "duration");
    int32_t profile = XJ_CYCLOIDAL;
    if (nargs > 4) {
        char *p = text_arg(4, "profile");
        if (!strcmp(p, "quintic")) profile = XJ_QUINTIC;
        else if (strcmp(p, "cycloidal")) input_error("profile", "expected 'cycloidal' or 'quintic'");
    }
    check(xj_trajectory_move_to(t, target, len, duration, profile), "move");
}

static void cmd_trajectory_pause(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 0);
    (void)plhs;
    check(xj_trajectory_pause(handle_arg(1, "trajectory"), scalar_arg(2, "duration")), "pause");
}

static void cmd_trajectory_eval(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 3);
    XjTrajectory *t = handle_arg(1, "trajectory");
    size_t dim = count(arg(2, "dim"), "dim");
    double time = scalar_arg(3, "t");
    mxArray *q = mxCreateDoubleMatrix(dim, 1, mxREAL), *qd = mxCreateDoubleMatrix(dim, 1, mxREAL),
            *qdd = mxCreateDoubleMatrix(dim, 1, mxREAL);
    double dummy[3];
    check(xj_trajectory_eval(t, time, dim ? mxGetPr(q) : dummy, dim ? mxGetPr(qd) : dummy + 1, dim ? mxGetPr(qdd) : dummy + 2, dim),
          "trajectory");
    plhs[0] = q;
    if (nlhs > 1) plhs[1] = qd;
    if (nlhs > 2) plhs[2] = qdd;
}

static void cmd_trajectory_duration(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    double d;
    check(xj_trajectory_duration(handle_arg(1, "trajectory"), &d), "trajectory");
    plhs[0] = real(d);
}

/* ---- the closed-loop run ---- */

static int field_is(const char *name, const char *const *known, size_t n_known) {
    for (size_t k = 0; k < n_known; k++)
        if (!strcmp(name, known[k])) return 1;
    return 0;
}

/* Refuses a field of `s` that is not in `known` (a typo would be ignored otherwise). */
static void known_fields(const mxArray *s, const char *what, const char *const *known, size_t n_known) {
    for (int k = 0; k < mxGetNumberOfFields(s); k++) {
        const char *name = mxGetFieldNameByNumber(s, k);
        if (!field_is(name, known, n_known)) {
            char reason[600];
            size_t at = (size_t)snprintf(reason, sizeof reason, "unknown field '%s'; known:", name);
            for (size_t j = 0; j < n_known && at < sizeof reason - 40; j++)
                at += (size_t)snprintf(reason + at, sizeof reason - at, " %s", known[j]);
            input_error(what, reason);
        }
    }
}

static const mxArray *field(const mxArray *s, const char *name) {
    const mxArray *f = mxGetField(s, 0, name);
    return f && !mxIsEmpty(f) ? f : NULL;
}

static double number_field(const mxArray *s, const char *name, const char *what, double fallback) {
    const mxArray *f = field(s, name);
    if (!f) return fallback;
    char label[120];
    snprintf(label, sizeof label, "%s.%s", what, name);
    return scalar(f, label);
}

static int word_field(const mxArray *s, const char *name, const char *what, const char *const *words, int n_words) {
    const mxArray *f = field(s, name);
    if (!f) return 0;
    char label[120];
    snprintf(label, sizeof label, "%s.%s", what, name);
    char *v = text(f, label);
    for (int k = 0; k < n_words; k++)
        if (!strcmp(v, words[k])) return k;
    char reason[300];
    size_t at = (size_t)snprintf(reason, sizeof reason, "unknown '%s'; expected", v);
    for (int k = 0; k < n_words; k++) at += (size_t)snprintf(reason + at, sizeof reason - at, " '%s'", words[k]);
    input_error(label, reason);
    return 0;
}

static const char *const SERIES[] = {"t", "alpha", "alpha_dot", "alpha_measured", "alpha_dot_measured", "ee", "q_d",
                                     "tensions", "cable_tensions", "theta", "elongation", "f_ext", "f_measured", "lambda",
                                     "min_cable", "w", "gamma", "saturated", "clamped", "in_contact"};
#define N_SERIES (sizeof SERIES / sizeof SERIES[0])

/* simulate(robot, ctrl, trajectory, alpha0, options struct): a struct of arrays, one row per
 * control period. */
static void cmd_simulate(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    XjRobot *r = handle_arg(1, "robot");
    XjController *c = handle_arg(2, "controller");
    XjTrajectory *t = handle_arg(3, "trajectory");
    size_t la;
    const double *alpha0 = doubles_arg(4, "alpha0", &la);
    XjSimOptions o;
    check(xj_sim_options_default(&o), "options");
    XjWall wall;
    const double *fr = NULL;
    size_t lfr = 0;
    if (nargs > 5 && !mxIsEmpty(args[5])) {
        const mxArray *s = args[5];
        if (!mxIsStruct(s) || mxGetNumberOfElements(s) != 1) input_error("options", "expected a scalar struct");
        static const char *const known[] = {"duration", "control_period", "substeps", "integrator", "cables", "motor_friction",
                                            "f_max", "wall", "user_force", "sensors", "force_reference", "max_saturated_time"};
        known_fields(s, "options", known, sizeof known / sizeof known[0]);
        o.duration = number_field(s, "duration", "options", o.duration);
        o.control_period = number_field(s, "control_period", "options", o.control_period);
        if (field(s, "substeps")) o.substeps = count(field(s, "substeps"), "options.substeps");
        static const char *const integrators[] = {"rk4", "semi-implicit-euler"};
        o.plant.integrator = word_field(s, "integrator", "options", integrators, 2);
        static const char *const cables[] = {"rigid", "elastic", "elastic-constant"};
        o.plant.cables = word_field(s, "cables", "options", cables, 3);
        o.plant.motor_friction = number_field(s, "motor_friction", "options", 0.0) != 0.0;
        o.plant.f_max = number_field(s, "f_max", "options", 0.0);
        o.max_saturated_time = number_field(s, "max_saturated_time", "options", 0.0);
        const mxArray *w = field(s, "wall");
        if (w) {
            if (!mxIsStruct(w) || mxGetNumberOfElements(w) != 1) input_error("options.wall", "expected a scalar struct");
            static const char *const wk[] = {"position", "normal_sign", "stiffness", "damping", "friction"};
            known_fields(w, "options.wall", wk, 5);
            if (!field(w, "position")) input_error("options.wall.position", "missing");
            wall.position = number_field(w, "position", "options.wall", 0.0);
            wall.normal_sign = number_field(w, "normal_sign", "options.wall", 1.0);
            wall.stiffness = number_field(w, "stiffness", "options.wall", 1e5);
            wall.damping = number_field(w, "damping", "options.wall", 100.0);
            wall.friction = number_field(w, "friction", "options.wall", 0.0);
            o.wall = &wall;
        }
        const mxArray *uf = field(s, "user_force");
        if (uf) {
            if (!is_real_double(uf) || mxGetNumberOfElements(uf) != 2) input_error("options.user_force", "expected 2 values [f_x, f_y] [N]");
            o.user_force[0] = mxGetPr(uf)[0];
            o.user_force[1] = mxGetPr(uf)[1];
            o.has_user_force = 1;
        }
        const mxArray *f = field(s, "force_reference");
        if (f) fr = doubles(f, "options.force_reference", &lfr);
        const mxArray *se = field(s, "sensors");
        if (se) {
            if (!mxIsStruct(se) || mxGetNumberOfElements(se) != 1) input_error("options.sensors", "expected a scalar struct");
            static const char *const sk[] = {"joints", "joint_resolution", "motor_resolution", "velocity_filter_hz", "force_noise",
                                             "force_filter_hz", "seed", "estimator_elastic", "estimator_stiffness_at_tension"};
            known_fields(se, "options.sensors", sk, sizeof sk / sizeof sk[0]);
            static const char *const sources[] = {"exact", "encoders", "motor-encoders"};
            o.sensors.joints = word_field(se, "joints", "options.sensors", sources, 3);
            o.sensors.joint_resolution = number_field(se, "joint_resolution", "options.sensors", 0.0);
            o.sensors.motor_resolution = number_field(se, "motor_resolution", "options.sensors", 0.0);
            o.sensors.velocity_filter_hz = number_field(se, "velocity_filter_hz", "options.sensors", 0.0);
            o.sensors.force_noise = number_field(se, "force_noise", "options.sensors", 0.0);
            o.sensors.force_filter_hz = number_field(se, "force_filter_hz", "options.sensors", 0.0);
            if (field(se, "seed")) o.sensors.seed = (uint64_t)count(field(se, "seed"), "options.sensors.seed");
            o.sensors.estimator_elastic = number_field(se, "estimator_elastic", "options.sensors", 0.0) != 0.0;
            o.sensors.estimator_stiffness_at_tension = number_field(se, "estimator_stiffness_at_tension", "options.sensors", 0.0) != 0.0;
        }
    }
    XjRun *run = NULL;
    check(xj_simulate(r, c, t, fr, lfr, alpha0, la, &o, &run), "simulate");
    size_t rows;
    int32_t stopped;
    double when;
    char reason[512];
    if (xj_run_rows(run, &rows, &stopped, &when, reason, sizeof reason) != XJ_OK) {
        xj_run_free(run);
        check(XJ_ERR_STATE, "simulate");
    }
    const char *names[N_SERIES + 2];
    for (size_t k = 0; k < N_SERIES; k++) names[k] = SERIES[k];
    names[N_SERIES] = "stopped_at";
    names[N_SERIES + 1] = "stopped_reason";
    mxArray *s = mxCreateStructMatrix(1, 1, (int)(N_SERIES + 2), names);
    double *buf = NULL;
    for (size_t k = 0; k < N_SERIES; k++) {
        size_t width;
        int st = xj_run_width(run, SERIES[k], &width);
        if (st == XJ_OK) {
            buf = mxRealloc(buf, (rows * width + 1) * sizeof *buf);
            st = xj_run_series(run, SERIES[k], buf, rows * width);
        }
        if (st != XJ_OK) {
            xj_run_free(run);
            check(st, "simulate");
        }
        mxArray *a = from_row_major(buf, rows, width);
        int one_based = !strcmp(SERIES[k], "min_cable");
        int flag = !strcmp(SERIES[k], "saturated") || !strcmp(SERIES[k], "clamped") || !strcmp(SERIES[k], "in_contact");
        if (one_based)
            for (size_t i = 0; i < rows; i++) mxGetPr(a)[i] = mxGetPr(a)[i] >= 0 ? mxGetPr(a)[i] + 1.0 : 0.0;
        if (flag) {
            mxArray *l = mxCreateLogicalMatrix(rows, 1);
            for (size_t i = 0; i < rows; i++) mxGetLogicals(l)[i] = mxGetPr(a)[i] != 0.0;
            mxDestroyArray(a);
            a = l;
        }
        mxSetField(s, 0, SERIES[k], a);
    }
    xj_run_free(run);
    mxSetField(s, 0, "stopped_at", real(stopped ? when : NAN));
    mxSetField(s, 0, "stopped_reason", mxCreateString(stopped ? reason : ""));
    plhs[0] = s;
}

static void cmd_version(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
    uint32_t abi;
    check(xj_abi_version(&abi), "version");
    char v[64];
    snprintf(v, sizeof v, "%s (C ABI %u)", XJ_VERSION, abi);
    plhs[0] = mxCreateString(v);
}

/* allocations(): the number of the C ABI's heap allocations so far (a build with the counter). */
static void cmd_allocations(int nlhs, mxArray **plhs) {
    want_outputs(nlhs, 1);
#ifdef XJOINT_MEX_COUNT_ALLOCATIONS
    plhs[0] = real((double)allocations);
#else
    (void)plhs;
    mexErrMsgIdAndTxt("xjoint:state", "allocations: this xjoint_mex was built without the allocation counter "
                                      "(-DXJOINT_MEX_COUNT_ALLOCATIONS and the linker's --wrap, as build_mex.m does)");
#endif
}

/* ---- dispatch ---- */

typedef void (*Command)(int, mxArray **);
static const struct {
    const char *name;
    Command run;
} COMMANDS[] = {
    {"version", cmd_version},
    {"allocations", cmd_allocations},
    {"robot_preset", cmd_robot_preset},
    {"robot_file", cmd_robot_file},
    {"robot_toml", cmd_robot_toml},
    {"robot_chain", cmd_robot_chain},
    {"robot_free", cmd_robot_free},
    {"robot_sizes", cmd_robot_sizes},
    {"evaluate", cmd_robot_evaluate},
    {"end_effector", cmd_end_effector},
    {"forward_dynamics", cmd_forward_dynamics},
    {"rest_pose", cmd_rest_pose},
    {"equilibrium", cmd_equilibrium},
    {"distribute_tensions", cmd_distribute_tensions},
    {"controller_toml", cmd_controller_toml},
    {"controller_file", cmd_controller_file},
    {"controller_free", cmd_controller_free},
    {"controller_info", cmd_controller_info},
    {"step", cmd_step},
    {"reset", cmd_reset},
    {"get_state", cmd_get_state},
    {"set_state", cmd_set_state},
    {"diagnostics", cmd_diagnostics},
    {"linearize", cmd_linearize},
    {"linearize_closed_form", cmd_linearize_closed_form},
    {"stability_map", cmd_stability_map},
    {"trajectory_new", cmd_trajectory_new},
    {"trajectory_free", cmd_trajectory_free},
    {"trajectory_move", cmd_trajectory_move},
    {"trajectory_pause", cmd_trajectory_pause},
    {"trajectory_eval", cmd_trajectory_eval},
    {"trajectory_duration", cmd_trajectory_duration},
    {"simulate", cmd_simulate},
};

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    nargs = nrhs;
    args = prhs;
    command = "xjoint_mex";
    if (nrhs < 1 || !mxIsChar(prhs[0])) input_error("xjoint_mex", "the first argument is the command, a text");
    char *name = mxArrayToString(prhs[0]);
    if (!name) input_error("xjoint_mex", "the command could not be read");
    for (size_t k = 0; k < sizeof COMMANDS / sizeof COMMANDS[0]; k++) {
        if (!strcmp(name, COMMANDS[k].name)) {
            command = COMMANDS[k].name;
            COMMANDS[k].run(nlhs, plhs);
            return;
        }
    }
    mexErrMsgIdAndTxt("xjoint:input", "xjoint_mex: unknown command '%s'", name);
}
