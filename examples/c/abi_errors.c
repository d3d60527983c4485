/* Every function of the C ABI fed NULL pointers, NaN and wrong sizes: each
 * must return its error code (never crash, never write an output on an error),
 * keep a message, and leave the handle usable. Run under AddressSanitizer and
 * UndefinedBehaviorSanitizer by `make test-c`.
 * Prints "N passed, M failed" and exits 1 on a failure. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "xjoint.h"

static int passed = 0, failed = 0;

#define EXPECT(call, status)                                                                       \
    do {                                                                                           \
        int got_ = (call);                                                                         \
        if (got_ == (status)) {                                                                    \
            passed++;                                                                              \
        } else {                                                                                   \
            failed++;                                                                              \
            char m_[512];                                                                          \
            xj_last_error(m_, sizeof m_);                                                          \
            fprintf(stderr, "%s:%d: %s returned %d, expected %s (%d); last error: %s\n", __FILE__, \
                    __LINE__, #call, got_, #status, (int)(status), m_);                            \
        }                                                                                          \
    } while (0)

#define TRUE(cond)                                                                     \
    do {                                                                               \
        if (cond) {                                                                    \
            passed++;                                                                  \
        } else {                                                                       \
            failed++;                                                                  \
            fprintf(stderr, "%s:%d: not true: %s\n", __FILE__, __LINE__, #cond);       \
        }                                                                              \
    } while (0)

/* The thread's last message contains `word`. */
static int message_has(const char *word) {
    char m[512];
    if (xj_last_error(m, sizeof m) != XJ_OK) return 0;
    return strstr(m, word) != NULL;
}

int main(void) {
    const double nan = NAN;
    char buf[512];

    /* ---- library ---- */
    uint32_t version = 0;
    EXPECT(xj_abi_version(&version), XJ_OK);
    TRUE(version == XJ_ABI_VERSION);
    EXPECT(xj_abi_version(NULL), XJ_ERR_NULL);
    EXPECT(xj_last_error(NULL, 10), XJ_ERR_NULL);
    EXPECT(xj_last_error(buf, 0), XJ_ERR_SIZE);
    EXPECT(xj_last_error(buf, 4), XJ_OK); /* truncates */
    TRUE(strlen(buf) <= 3);

    /* ---- robot constructors ---- */
    XjRobot *robot = (XjRobot *)&buf; /* garbage: must be set to NULL on error */
    EXPECT(xj_robot_from_preset(NULL, &robot), XJ_ERR_NULL);
    TRUE(robot == NULL);
    EXPECT(xj_robot_from_preset("4j3c-force", NULL), XJ_ERR_NULL);
    EXPECT(xj_robot_from_preset("no-such-robot", &robot), XJ_ERR_INVALID);
    TRUE(robot == NULL && message_has("no-such-robot"));
    EXPECT(xj_robot_from_preset("\xff\xfe", &robot), XJ_ERR_UTF8);
    EXPECT(xj_robot_from_toml(NULL, &robot), XJ_ERR_NULL);
    EXPECT(xj_robot_from_toml("name = 3", &robot), XJ_ERR_INVALID);
    EXPECT(xj_robot_from_toml("not toml [", &robot), XJ_ERR_INVALID);
    EXPECT(xj_robot_chain(0, 2, &robot), XJ_ERR_INVALID);
    EXPECT(xj_robot_chain(100000, 4, &robot), XJ_ERR_INVALID);
    EXPECT(xj_robot_chain(8, 4, NULL), XJ_ERR_NULL);
    EXPECT(xj_robot_chain(8, 4, &robot), XJ_OK);
    EXPECT(xj_robot_free(robot), XJ_OK);
    EXPECT(xj_robot_free(NULL), XJ_OK); /* as free(NULL) */
    EXPECT(xj_robot_from_preset("4j3c-force", &robot), XJ_OK);
    TRUE(robot != NULL);

    /* ---- robot functions ---- */
    size_t n, nc, no;
    EXPECT(xj_robot_sizes(NULL, &n, &nc, &no), XJ_ERR_NULL);
    EXPECT(xj_robot_sizes(robot, NULL, &nc, &no), XJ_ERR_NULL);
    EXPECT(xj_robot_sizes(robot, &n, NULL, &no), XJ_ERR_NULL);
    EXPECT(xj_robot_sizes(robot, &n, &nc, NULL), XJ_ERR_NULL);
    EXPECT(xj_robot_sizes(robot, &n, &nc, &no), XJ_OK);
    TRUE(n == 4 && nc == 3 && no == 3);
    double alpha[4] = {0.1, 0.2, 0.3, -0.2}, alpha_dot[4] = {0}, bad[4] = {0.1, nan, 0.3, -0.2};
    double inf4[4] = {0.1, 0.2, INFINITY, -0.2};
    double out[64];
    /* named arrays (a compound literal's commas would split the EXPECT macro's argument) */
    double far[4] = {4.0, 0.0, 0.0, 0.0}, nan2[2] = {NAN, 0.0}, nan3[3] = {1.0, NAN, 1.0};
    double one_two[2] = {1.0, 2.0}, to[2] = {-0.25, 0.3}, big3[3] = {20.0, 200.0, 20.0};
    /* getters before any evaluation */
    EXPECT(xj_robot_end_effector(robot, out, 3), XJ_ERR_STATE);
    EXPECT(xj_robot_evaluate(NULL, alpha, 4, alpha_dot, 4), XJ_ERR_NULL);
    EXPECT(xj_robot_evaluate(robot, NULL, 4, alpha_dot, 4), XJ_ERR_NULL);
    EXPECT(xj_robot_evaluate(robot, alpha, 4, NULL, 4), XJ_ERR_NULL);
    EXPECT(xj_robot_evaluate(robot, alpha, 3, alpha_dot, 4), XJ_ERR_SIZE);
    TRUE(message_has("alpha") && message_has("expected 4"));
    EXPECT(xj_robot_evaluate(robot, alpha, 4, alpha_dot, 5), XJ_ERR_SIZE);
    EXPECT(xj_robot_evaluate(robot, bad, 4, alpha_dot, 4), XJ_ERR_NON_FINITE);
    TRUE(message_has("alpha[1]"));
    EXPECT(xj_robot_evaluate(robot, alpha, 4, inf4, 4), XJ_ERR_NON_FINITE);
    EXPECT(xj_robot_last_error(robot, buf, sizeof buf), XJ_OK);
    TRUE(strstr(buf, "alpha_dot[2]") != NULL);
    EXPECT(xj_robot_last_error(NULL, buf, sizeof buf), XJ_ERR_NULL);
    EXPECT(xj_robot_last_error(robot, NULL, 10), XJ_ERR_NULL);
    EXPECT(xj_robot_last_error(robot, buf, 0), XJ_ERR_SIZE);
    EXPECT(xj_robot_evaluate(robot, alpha, 4, alpha_dot, 4), XJ_OK);
    EXPECT(xj_robot_end_effector(NULL, out, 3), XJ_ERR_NULL);
    EXPECT(xj_robot_end_effector(robot, NULL, 3), XJ_ERR_NULL);
    EXPECT(xj_robot_end_effector(robot, out, 2), XJ_ERR_SIZE);
    EXPECT(xj_robot_end_effector(robot, out, 3), XJ_OK);
    EXPECT(xj_robot_jacobian(NULL, out, 12), XJ_ERR_NULL);
    EXPECT(xj_robot_jacobian(robot, NULL, 12), XJ_ERR_NULL);
    EXPECT(xj_robot_jacobian(robot, out, 8), XJ_ERR_SIZE);
    EXPECT(xj_robot_jacobian(robot, out, 12), XJ_OK);
    EXPECT(xj_robot_cable_matrix(NULL, out, 12), XJ_ERR_NULL);
    EXPECT(xj_robot_cable_matrix(robot, NULL, 12), XJ_ERR_NULL);
    EXPECT(xj_robot_cable_matrix(robot, out, 16), XJ_ERR_SIZE);
    EXPECT(xj_robot_cable_matrix(robot, out, 12), XJ_OK);
    EXPECT(xj_robot_mass_matrix(NULL, out, 16), XJ_ERR_NULL);
    EXPECT(xj_robot_mass_matrix(robot, NULL, 16), XJ_ERR_NULL);
    EXPECT(xj_robot_mass_matrix(robot, out, 4), XJ_ERR_SIZE);
    EXPECT(xj_robot_mass_matrix(robot, out, 16), XJ_OK);
    TRUE(out[1] == out[4] && out[0] > 0.0); /* symmetric, row-major */
    EXPECT(xj_robot_bias(NULL, out, 4), XJ_ERR_NULL);
    EXPECT(xj_robot_bias(robot, NULL, 4), XJ_ERR_NULL);
    EXPECT(xj_robot_bias(robot, out, 3), XJ_ERR_SIZE);
    EXPECT(xj_robot_bias(robot, out, 4), XJ_OK);
    /* a refused evaluation changes nothing: the getters give the last one */
    double bias_before[4], bias_after[4];
    EXPECT(xj_robot_bias(robot, bias_before, 4), XJ_OK);
    EXPECT(xj_robot_evaluate(robot, bad, 4, alpha_dot, 4), XJ_ERR_NON_FINITE);
    EXPECT(xj_robot_bias(robot, bias_after, 4), XJ_OK);
    TRUE(memcmp(bias_before, bias_after, sizeof bias_before) == 0);
    EXPECT(xj_robot_evaluate(robot, far, 4, alpha_dot, 4), XJ_OK);
    EXPECT(xj_robot_bias(robot, bias_after, 4), XJ_OK);
    TRUE(memcmp(bias_before, bias_after, sizeof bias_before) != 0);

    /* equilibrium */
    XjTarget t2[2] = {{XJ_TARGET_X, 0, -0.19}, {XJ_TARGET_Y, 0, 0.34}};
    XjTarget tnan[2] = {{XJ_TARGET_X, 0, -0.19}, {XJ_TARGET_Y, 0, NAN}};
    XjTarget tkind[2] = {{XJ_TARGET_X, 0, -0.19}, {17, 0, 0.34}};
    double a0[4], f0[3], res, fext[2] = {1.0, 0.0}, fext_nan[2] = {nan, 0.0};
    uint32_t mc;
    EXPECT(xj_robot_equilibrium(NULL, t2, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, NULL, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, t2, 1, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_SIZE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, nan, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_NON_FINITE);
    EXPECT(xj_robot_equilibrium(robot, tnan, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_NON_FINITE);
    EXPECT(xj_robot_equilibrium(robot, tkind, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_INVALID);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 2, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, fext, 1, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_SIZE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, fext_nan, 2, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_NON_FINITE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, bad, 4, a0, 4, f0, 3, &mc, &res), XJ_ERR_NON_FINITE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, alpha, 3, a0, 4, f0, 3, &mc, &res), XJ_ERR_SIZE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, NULL, 0, NULL, 4, f0, 3, &mc, &res), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, NULL, 0, a0, 3, f0, 3, &mc, &res), XJ_ERR_SIZE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, NULL, 0, a0, 4, NULL, 3, &mc, &res), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 4, &mc, &res), XJ_ERR_SIZE);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, NULL, &res), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, NULL), XJ_ERR_NULL);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, -1.0, NULL, 0, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_ERR_INVALID);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, fext, 2, NULL, 0, a0, 4, f0, 3, &mc, &res), XJ_OK);
    EXPECT(xj_robot_equilibrium(robot, t2, 2, 10.0, NULL, 0, a0, 4, a0, 4, f0, 3, &mc, &res), XJ_OK);

    /* ---- controllers ---- */
    XjController *ctrl = (XjController *)&buf;
    EXPECT(xj_controller_from_toml(NULL, "kind = \"pctc\"", &ctrl), XJ_ERR_NULL);
    TRUE(ctrl == NULL);
    EXPECT(xj_controller_from_toml(robot, NULL, &ctrl), XJ_ERR_NULL);
    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"", NULL), XJ_ERR_NULL);
    EXPECT(xj_controller_from_toml(robot, "kind = \"nope\"", &ctrl), XJ_ERR_INVALID);
    TRUE(message_has("controller.kind"));
    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\nomegaa = 3.0", &ctrl), XJ_ERR_INVALID);
    TRUE(message_has("controller.omegaa"));
    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\nomega = -3.0", &ctrl), XJ_ERR_INVALID);
    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\nomega = nan", &ctrl), XJ_ERR_INVALID);
    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\nf_desired = [3.0]", &ctrl), XJ_ERR_INVALID);
    EXPECT(xj_controller_from_toml(robot, "kind = \"phfmc\"\nf_desired = [3.0, 1.0]", &ctrl), XJ_ERR_SIZE);
    EXPECT(xj_controller_from_toml(robot, "kind = \"phfmc\"\nf_desired = [nan]", &ctrl), XJ_ERR_NON_FINITE);
    EXPECT(xj_controller_from_toml(robot, "kind = \"joint-ctc\"", &ctrl), XJ_ERR_INVALID); /* 3 cables, 4 joints */
    EXPECT(xj_controller_from_toml(robot, "kind = [", &ctrl), XJ_ERR_INVALID);
    EXPECT(xj_controller_from_toml(robot, "kind = \"phfmc\"\nf_desired = [3.0]\nf_max = 92.3", &ctrl), XJ_OK);
    EXPECT(xj_controller_free(ctrl), XJ_OK);
    EXPECT(xj_controller_free(NULL), XJ_OK);
    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\nm_d = 2.0", &ctrl), XJ_ERR_INVALID);
    TRUE(message_has("not a setting of pctc"));

    /* robot and controller from a scenario file */
    XjRobot *file_robot = NULL;
    XjController *file_ctrl = NULL;
    EXPECT(xj_controller_from_file(NULL, &file_robot, &file_ctrl), XJ_ERR_NULL);
    EXPECT(xj_controller_from_file("examples/seed000-fig11-phfmc-wall.toml", NULL, &file_ctrl), XJ_ERR_NULL);
    EXPECT(xj_controller_from_file("examples/seed000-fig11-phfmc-wall.toml", &file_robot, NULL), XJ_ERR_NULL);
    EXPECT(xj_controller_from_file("examples/no-such-scenario.toml", &file_robot, &file_ctrl), XJ_ERR_INVALID);
    TRUE(file_robot == NULL && file_ctrl == NULL && message_has("no-such-scenario.toml"));
    EXPECT(xj_controller_from_file("examples/seed000-fig11-phfmc-wall.toml", &file_robot, &file_ctrl), XJ_OK);
    TRUE(file_robot != NULL && file_ctrl != NULL);
    EXPECT(xj_controller_free(file_ctrl), XJ_OK);
    EXPECT(xj_robot_free(file_robot), XJ_OK);

    EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\nf_max = 92.3", &ctrl), XJ_OK);

    int32_t kind;
    XjControllerSizes cs;
    XjDiagnostics dg;
    EXPECT(xj_controller_kind(NULL, &kind), XJ_ERR_NULL);
    EXPECT(xj_controller_kind(ctrl, NULL), XJ_ERR_NULL);
    EXPECT(xj_controller_kind(ctrl, &kind), XJ_OK);
    TRUE(kind == XJ_PCTC);
    EXPECT(xj_controller_sizes(NULL, &cs), XJ_ERR_NULL);
    EXPECT(xj_controller_sizes(ctrl, NULL), XJ_ERR_NULL);
    EXPECT(xj_controller_sizes(ctrl, &cs), XJ_OK);
    TRUE(cs.n_joints == 4 && cs.n_cables == 3 && cs.n_reference == 2 && cs.n_force == 0 && cs.n_state == 2);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, NULL, 0, NULL, 0, NULL, 0), XJ_ERR_STATE); /* no step yet */

    double q[2] = {-0.2, 0.3}, qd[2] = {0}, qdd[2] = {0}, qnan[2] = {nan, 0.3}, f[3] = {-1, -1, -1};
    double fm[2] = {0.5, 0.0}, fd[1] = {3.0};
#define STEP(c, a, na, ad, nad, fe, nfe, q_, qd_, qdd_, nq, fd_, nfd, dt, t, nt) \
    xj_controller_step(c, a, na, ad, nad, fe, nfe, q_, qd_, qdd_, nq, fd_, nfd, dt, t, nt)
    EXPECT(STEP(NULL, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, NULL, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, NULL, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 2, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, NULL, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, NULL, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, NULL, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, NULL, 3), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 3, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_SIZE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 3, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_SIZE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, fm, 1, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_SIZE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 3, NULL, 0, 1e-3, f, 3), XJ_ERR_SIZE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, fd, 1, 1e-3, f, 3), XJ_ERR_SIZE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 4), XJ_ERR_SIZE);
    EXPECT(STEP(ctrl, bad, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, inf4, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, nan2, 2, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, qnan, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qnan, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qnan, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, nan, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, 0.0, f, 3), XJ_ERR_INVALID);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, NULL, 0, q, qd, qdd, 2, NULL, 0, -1e-3, f, 3), XJ_ERR_INVALID);
    TRUE(f[0] == -1 && f[1] == -1 && f[2] == -1); /* no output written on an error */
    EXPECT(xj_controller_last_error(ctrl, buf, sizeof buf), XJ_OK);
    TRUE(strstr(buf, "dt") != NULL);
    EXPECT(xj_controller_last_error(NULL, buf, sizeof buf), XJ_ERR_NULL);
    EXPECT(xj_controller_last_error(ctrl, NULL, 4), XJ_ERR_NULL);
    EXPECT(STEP(ctrl, alpha, 4, alpha_dot, 4, fm, 2, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_OK);
    TRUE(f[0] >= 10.0 - 1e-9 && f[1] >= 10.0 - 1e-9 && f[2] >= 10.0 - 1e-9);

    double gamma[16], w[16];
    uint8_t sat[3];
    EXPECT(xj_controller_diagnostics(NULL, &dg, NULL, 0, NULL, 0, NULL, 0), XJ_ERR_NULL);
    EXPECT(xj_controller_diagnostics(ctrl, NULL, NULL, 0, NULL, 0, NULL, 0), XJ_ERR_NULL);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, NULL, 3, NULL, 0, NULL, 0), XJ_ERR_NULL);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, gamma, 0, NULL, 0, NULL, 0), XJ_ERR_SIZE);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, NULL, 0, NULL, 2, NULL, 0), XJ_ERR_NULL);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, NULL, 0, w, 1, NULL, 0), XJ_ERR_SIZE);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, NULL, 0, NULL, 0, NULL, 3), XJ_ERR_NULL);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, NULL, 0, NULL, 0, sat, 2), XJ_ERR_SIZE);
    EXPECT(xj_controller_diagnostics(ctrl, &dg, gamma, 16, w, 16, sat, 3), XJ_OK);
    TRUE(dg.n_w == 2 && dg.n_gamma == 2 && dg.min_cable >= 0 && dg.min_cable < 3 && dg.in_contact == 0);

    double st[2];
    EXPECT(xj_controller_get_state(NULL, st, 2), XJ_ERR_NULL);
    EXPECT(xj_controller_get_state(ctrl, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_controller_get_state(ctrl, st, 3), XJ_ERR_SIZE);
    EXPECT(xj_controller_get_state(ctrl, st, 2), XJ_OK);
    TRUE(st[0] != 0.0); /* the integral of a non-zero error */
    EXPECT(xj_controller_set_state(NULL, st, 2), XJ_ERR_NULL);
    EXPECT(xj_controller_set_state(ctrl, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_controller_set_state(ctrl, st, 1), XJ_ERR_SIZE);
    EXPECT(xj_controller_set_state(ctrl, qnan, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_controller_set_state(ctrl, one_two, 2), XJ_OK);
    EXPECT(xj_controller_get_state(ctrl, st, 2), XJ_OK);
    TRUE(st[0] == 1.0 && st[1] == 2.0);
    EXPECT(xj_controller_reset(NULL), XJ_ERR_NULL);
    EXPECT(xj_controller_reset(ctrl), XJ_OK);
    EXPECT(xj_controller_get_state(ctrl, st, 2), XJ_OK);
    TRUE(st[0] == 0.0 && st[1] == 0.0);

    /* a force-controlled law: the force reference's size */
    XjController *ph = NULL;
    EXPECT(xj_controller_from_toml(robot, "kind = \"phfmc\"\nforce_outputs = \"x\"", &ph), XJ_OK);
    EXPECT(STEP(ph, alpha, 4, alpha_dot, 4, fm, 2, q, qd, qdd, 2, fd, 2, 1e-3, f, 3), XJ_ERR_SIZE);
    EXPECT(STEP(ph, alpha, 4, alpha_dot, 4, fm, 2, q, qd, qdd, 2, NULL, 1, 1e-3, f, 3), XJ_ERR_NULL);
    EXPECT(STEP(ph, alpha, 4, alpha_dot, 4, fm, 2, q, qd, qdd, 2, nan2, 1, 1e-3, f, 3), XJ_ERR_NON_FINITE);
    EXPECT(STEP(ph, alpha, 4, alpha_dot, 4, fm, 2, q, qd, qdd, 2, fd, 1, 1e-3, f, 3), XJ_OK);
    /* no f_desired in its table: each step gives the force */
    EXPECT(STEP(ph, alpha, 4, alpha_dot, 4, fm, 2, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_ERR_INVALID);
    TRUE(message_has("desired force"));
    EXPECT(xj_controller_free(ph), XJ_OK);

    /* ---- trajectories ---- */
    XjTrajectory *tr = (XjTrajectory *)&buf;
    EXPECT(xj_trajectory_new(NULL, 2, &tr), XJ_ERR_NULL);
    TRUE(tr == NULL);
    EXPECT(xj_trajectory_new(q, 0, &tr), XJ_ERR_INVALID);
    EXPECT(xj_trajectory_new(qnan, 2, &tr), XJ_ERR_NON_FINITE);
    EXPECT(xj_trajectory_new(q, 2, NULL), XJ_ERR_NULL);
    EXPECT(xj_trajectory_new(q, 2, &tr), XJ_OK);
    EXPECT(xj_trajectory_move_to(NULL, q, 2, 1.0, XJ_CYCLOIDAL), XJ_ERR_NULL);
    EXPECT(xj_trajectory_move_to(tr, NULL, 2, 1.0, XJ_CYCLOIDAL), XJ_ERR_NULL);
    EXPECT(xj_trajectory_move_to(tr, q, 3, 1.0, XJ_CYCLOIDAL), XJ_ERR_SIZE);
    EXPECT(xj_trajectory_move_to(tr, qnan, 2, 1.0, XJ_CYCLOIDAL), XJ_ERR_NON_FINITE);
    EXPECT(xj_trajectory_move_to(tr, q, 2, nan, XJ_CYCLOIDAL), XJ_ERR_NON_FINITE);
    EXPECT(xj_trajectory_move_to(tr, q, 2, -1.0, XJ_CYCLOIDAL), XJ_ERR_INVALID);
    EXPECT(xj_trajectory_move_to(tr, q, 2, 1.0, 7), XJ_ERR_INVALID);
    EXPECT(xj_trajectory_move_to(tr, to, 2, 1.0, XJ_QUINTIC), XJ_OK);
    EXPECT(xj_trajectory_pause(NULL, 1.0), XJ_ERR_NULL);
    EXPECT(xj_trajectory_pause(tr, nan), XJ_ERR_NON_FINITE);
    EXPECT(xj_trajectory_pause(tr, 0.0), XJ_ERR_INVALID);
    EXPECT(xj_trajectory_pause(tr, 0.5), XJ_OK);
    double dur = 0.0;
    EXPECT(xj_trajectory_duration(NULL, &dur), XJ_ERR_NULL);
    EXPECT(xj_trajectory_duration(tr, NULL), XJ_ERR_NULL);
    EXPECT(xj_trajectory_duration(tr, &dur), XJ_OK);
    TRUE(dur == 1.5);
    double tq[2], tqd[2], tqdd[2];
    EXPECT(xj_trajectory_eval(NULL, 0.5, tq, tqd, tqdd, 2), XJ_ERR_NULL);
    EXPECT(xj_trajectory_eval(tr, 0.5, NULL, tqd, tqdd, 2), XJ_ERR_NULL);
    EXPECT(xj_trajectory_eval(tr, 0.5, tq, NULL, tqdd, 2), XJ_ERR_NULL);
    EXPECT(xj_trajectory_eval(tr, 0.5, tq, tqd, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_trajectory_eval(tr, 0.5, tq, tqd, tqdd, 1), XJ_ERR_SIZE);
    EXPECT(xj_trajectory_eval(tr, nan, tq, tqd, tqdd, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_trajectory_eval(tr, 0.5, tq, tqd, tqdd, 2), XJ_OK);
    TRUE(fabs(tq[0] + 0.225) < 1e-12 && tqd[0] < 0.0); /* half-way, moving to -x */
    EXPECT(xj_trajectory_last_error(tr, buf, sizeof buf), XJ_OK);
    EXPECT(xj_trajectory_last_error(NULL, buf, sizeof buf), XJ_ERR_NULL);
    EXPECT(xj_trajectory_free(tr), XJ_OK);
    EXPECT(xj_trajectory_free(NULL), XJ_OK);

    /* ---- plant ---- */
    XjPlantOptions po;
    EXPECT(xj_plant_options_default(NULL), XJ_ERR_NULL);
    EXPECT(xj_plant_options_default(&po), XJ_OK);
    XjPlant *plant = (XjPlant *)&buf;
    EXPECT(xj_plant_new(NULL, &po, &plant), XJ_ERR_NULL);
    TRUE(plant == NULL);
    EXPECT(xj_plant_new(robot, NULL, &plant), XJ_ERR_NULL);
    EXPECT(xj_plant_new(robot, &po, NULL), XJ_ERR_NULL);
    po.cables = 9;
    EXPECT(xj_plant_new(robot, &po, &plant), XJ_ERR_INVALID);
    po.cables = XJ_CABLES_ELASTIC; /* 4j3c-force has no [elasticity] */
    EXPECT(xj_plant_new(robot, &po, &plant), XJ_ERR_INVALID);
    po.cables = XJ_CABLES_RIGID;
    po.integrator = 5;
    EXPECT(xj_plant_new(robot, &po, &plant), XJ_ERR_INVALID);
    po.integrator = XJ_RK4;
    po.f_max = nan;
    EXPECT(xj_plant_new(robot, &po, &plant), XJ_ERR_NON_FINITE);
    po.f_max = -3.0;
    EXPECT(xj_plant_new(robot, &po, &plant), XJ_ERR_INVALID);
    po.f_max = 92.3;
    EXPECT(xj_plant_new(robot, &po, &plant), XJ_OK);
    XjWall wall = {-0.22, 1.0, 1e5, 200.0, 0.1};
    XjWall wbad = wall;
    EXPECT(xj_plant_set_wall(NULL, &wall), XJ_ERR_NULL);
    wbad.position = nan;
    EXPECT(xj_plant_set_wall(plant, &wbad), XJ_ERR_NON_FINITE);
    wbad = wall;
    wbad.normal_sign = 0.5;
    EXPECT(xj_plant_set_wall(plant, &wbad), XJ_ERR_INVALID);
    wbad = wall;
    wbad.stiffness = -1.0;
    EXPECT(xj_plant_set_wall(plant, &wbad), XJ_ERR_INVALID);
    EXPECT(xj_plant_set_wall(plant, &wall), XJ_OK);
    EXPECT(xj_plant_set_wall(plant, NULL), XJ_OK); /* removes it */
    EXPECT(xj_plant_set_user_force(NULL, fm, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_set_user_force(plant, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_set_user_force(plant, fm, 3), XJ_ERR_SIZE);
    EXPECT(xj_plant_set_user_force(plant, nan2, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_plant_set_user_force(plant, fm, 2), XJ_OK);
    EXPECT(xj_plant_set_user_force(plant, NULL, 0), XJ_OK);
    EXPECT(xj_plant_set_rest(NULL, a0, 4), XJ_ERR_NULL);
    EXPECT(xj_plant_set_rest(plant, NULL, 4), XJ_ERR_NULL);
    EXPECT(xj_plant_set_rest(plant, a0, 5), XJ_ERR_SIZE);
    EXPECT(xj_plant_set_rest(plant, bad, 4), XJ_ERR_NON_FINITE);
    EXPECT(xj_plant_set_rest(plant, a0, 4), XJ_OK);
    int32_t clamped = -1;
    EXPECT(xj_plant_set_commands(NULL, f0, 3, &clamped), XJ_ERR_NULL);
    EXPECT(xj_plant_set_commands(plant, NULL, 3, &clamped), XJ_ERR_NULL);
    EXPECT(xj_plant_set_commands(plant, f0, 2, &clamped), XJ_ERR_SIZE);
    EXPECT(xj_plant_set_commands(plant, nan3, 3, &clamped), XJ_ERR_NON_FINITE);
    EXPECT(xj_plant_set_commands(plant, big3, 3, &clamped), XJ_OK);
    TRUE(clamped == 1);
    EXPECT(xj_plant_set_commands(plant, f0, 3, NULL), XJ_OK); /* clamped is optional */
    EXPECT(xj_plant_step(NULL, 1e-4, 10), XJ_ERR_NULL);
    EXPECT(xj_plant_step(plant, nan, 10), XJ_ERR_NON_FINITE);
    EXPECT(xj_plant_step(plant, 0.0, 10), XJ_ERR_INVALID);
    EXPECT(xj_plant_step(plant, 1e-4, 0), XJ_ERR_INVALID);
    EXPECT(xj_plant_step(plant, 1e-4, 10), XJ_OK);
    double pa[4], pad[4], pee[3], pfe[2], pt[3];
    EXPECT(xj_plant_observe(NULL, pa, 4, pad, 4, pee, 3, pfe, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_observe(plant, NULL, 4, pad, 4, pee, 3, pfe, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_observe(plant, pa, 4, NULL, 4, pee, 3, pfe, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_observe(plant, pa, 4, pad, 4, NULL, 3, pfe, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_observe(plant, pa, 4, pad, 4, pee, 3, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_plant_observe(plant, pa, 3, pad, 4, pee, 3, pfe, 2), XJ_ERR_SIZE);
    EXPECT(xj_plant_observe(plant, pa, 4, pad, 5, pee, 3, pfe, 2), XJ_ERR_SIZE);
    EXPECT(xj_plant_observe(plant, pa, 4, pad, 4, pee, 2, pfe, 2), XJ_ERR_SIZE);
    EXPECT(xj_plant_observe(plant, pa, 4, pad, 4, pee, 3, pfe, 3), XJ_ERR_SIZE);
    EXPECT(xj_plant_observe(plant, pa, 4, pad, 4, pee, 3, pfe, 2), XJ_OK);
    EXPECT(xj_plant_tensions(NULL, pt, 3), XJ_ERR_NULL);
    EXPECT(xj_plant_tensions(plant, NULL, 3), XJ_ERR_NULL);
    EXPECT(xj_plant_tensions(plant, pt, 4), XJ_ERR_SIZE);
    EXPECT(xj_plant_tensions(plant, pt, 3), XJ_OK);
    TRUE(fabs(pt[0] - f0[0]) < 1e-12);
    EXPECT(xj_plant_last_error(plant, buf, sizeof buf), XJ_OK);
    EXPECT(xj_plant_last_error(NULL, buf, sizeof buf), XJ_ERR_NULL);

    /* ---- sensors ---- */
    XjSensorOptions so;
    EXPECT(xj_sensor_options_default(NULL), XJ_ERR_NULL);
    EXPECT(xj_sensor_options_default(&so), XJ_OK);
    XjSensors *sensors = (XjSensors *)&buf;
    EXPECT(xj_sensors_new(NULL, &so, 1e-3, &sensors), XJ_ERR_NULL);
    TRUE(sensors == NULL);
    EXPECT(xj_sensors_new(robot, NULL, 1e-3, &sensors), XJ_ERR_NULL);
    EXPECT(xj_sensors_new(robot, &so, 1e-3, NULL), XJ_ERR_NULL);
    EXPECT(xj_sensors_new(robot, &so, nan, &sensors), XJ_ERR_NON_FINITE);
    EXPECT(xj_sensors_new(robot, &so, 0.0, &sensors), XJ_ERR_INVALID);
    so.joints = 3;
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_ERR_INVALID);
    so.joints = XJ_JOINTS_MOTOR_ENCODERS; /* 3 cables cannot estimate 4 joints */
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_ERR_INVALID);
    so.joints = XJ_JOINTS_ENCODERS;
    so.velocity_filter_hz = 600.0; /* above half the sampling rate */
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_ERR_INVALID);
    so.velocity_filter_hz = nan;
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_ERR_NON_FINITE);
    so.velocity_filter_hz = -1.0;
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_ERR_INVALID);
    so.velocity_filter_hz = 30.0;
    so.force_noise = -0.1;
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_ERR_INVALID);
    so.force_noise = 0.05;
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &sensors), XJ_OK);
    double sa[4], sad[4], sf[2], cmd[3] = {10.0, 10.0, 10.0};
    EXPECT(xj_sensors_measure(NULL, plant, cmd, 3, sa, 4, sad, 4, sf, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure(sensors, NULL, cmd, 3, sa, 4, sad, 4, sf, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure(sensors, plant, NULL, 3, sa, 4, sad, 4, sf, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, NULL, 4, sad, 4, sf, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, sa, 4, NULL, 4, sf, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, sa, 4, sad, 4, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 2, sa, 4, sad, 4, sf, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, sa, 3, sad, 4, sf, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, sa, 4, sad, 3, sf, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, sa, 4, sad, 4, sf, 3), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure(sensors, plant, nan3, 3, sa, 4, sad, 4, sf, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_sensors_measure(sensors, plant, cmd, 3, sa, 4, sad, 4, sf, 2), XJ_OK);
    TRUE(fabs(sa[0] - pa[0]) < 1e-5); /* 19-bit encoders */
    EXPECT(xj_sensors_last_error(sensors, buf, sizeof buf), XJ_OK);
    EXPECT(xj_sensors_last_error(NULL, buf, sizeof buf), XJ_ERR_NULL);
    /* the raw path: a handle serves one path */
    double rd[4] = {0.1, 0.2, 0.3, -0.2}, rfo[2];
    EXPECT(xj_sensors_measure_raw(sensors, rd, 4, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_STATE);
    XjSensors *rs = NULL;
    EXPECT(xj_sensors_new(robot, &so, 1e-3, &rs), XJ_OK);
    EXPECT(xj_sensors_set_start(NULL, a0, 4), XJ_ERR_NULL);
    EXPECT(xj_sensors_set_start(rs, NULL, 4), XJ_ERR_NULL);
    EXPECT(xj_sensors_set_start(rs, a0, 3), XJ_ERR_SIZE);
    EXPECT(xj_sensors_set_start(rs, bad, 4), XJ_ERR_NON_FINITE);
    EXPECT(xj_sensors_set_start(rs, a0, 4), XJ_OK);
    EXPECT(xj_sensors_restart(NULL), XJ_ERR_NULL);
    EXPECT(xj_sensors_restart(rs), XJ_OK);
    EXPECT(xj_sensors_measure_raw(NULL, rd, 4, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, NULL, 4, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, rd, 3, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure_raw(rs, bad, 4, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, NULL, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 3, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, nan2, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, NULL, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 4, sa, 4, sad, 4, rfo, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, nan3, 3, sa, 4, sad, 4, rfo, 2), XJ_ERR_NON_FINITE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, NULL, 4, sad, 4, rfo, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, sa, 5, sad, 4, rfo, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, sa, 4, NULL, 4, rfo, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, sa, 4, sad, 3, rfo, 2), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, sa, 4, sad, 4, NULL, 2), XJ_ERR_NULL);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 1), XJ_ERR_SIZE);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, fm, 2, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_OK);
    EXPECT(xj_sensors_measure_raw(rs, rd, 4, NULL, 0, cmd, 3, sa, 4, sad, 4, rfo, 2), XJ_OK); /* no force sensor */
    EXPECT(xj_sensors_measure(rs, plant, cmd, 3, sa, 4, sad, 4, sf, 2), XJ_ERR_STATE);
    EXPECT(xj_sensors_free(rs), XJ_OK);
    double bars[4], motors[3];
    EXPECT(xj_plant_encoders(NULL, bars, 4, motors, 3), XJ_ERR_NULL);
    EXPECT(xj_plant_encoders(plant, NULL, 4, motors, 3), XJ_ERR_NULL);
    EXPECT(xj_plant_encoders(plant, bars, 4, NULL, 3), XJ_ERR_NULL);
    EXPECT(xj_plant_encoders(plant, bars, 3, motors, 3), XJ_ERR_SIZE);
    EXPECT(xj_plant_encoders(plant, bars, 4, motors, 4), XJ_ERR_SIZE);
    EXPECT(xj_plant_encoders(plant, bars, 4, motors, 3), XJ_OK);
    /* a sensor chain of another robot on this plant */
    XjRobot *other = NULL;
    XjSensors *other_sensors = NULL;
    EXPECT(xj_robot_from_preset("6j4c", &other), XJ_OK);
    EXPECT(xj_sensor_options_default(&so), XJ_OK);
    EXPECT(xj_sensors_new(other, &so, 1e-3, &other_sensors), XJ_OK);
    double oa[6], oad[6], oc[4] = {10, 10, 10, 10};
    EXPECT(xj_sensors_measure(other_sensors, plant, oc, 4, oa, 6, oad, 6, sf, 2), XJ_ERR_INVALID);
    EXPECT(xj_sensors_free(other_sensors), XJ_OK);
    EXPECT(xj_robot_free(other), XJ_OK);

    /* spatial robots: bad names, sizes, outputs and limits */
    XjSpatialRobot *sr = NULL;
    XjSpatialController *sc = NULL;
    EXPECT(xj_spatial_robot_from_preset("4j3c-force", &sr), XJ_ERR_INVALID); /* a planar preset */
    TRUE(sr == NULL);
    EXPECT(xj_spatial_robot_from_toml("joints = 1", &sr), XJ_ERR_INVALID);
    EXPECT(xj_spatial_robot_from_preset("4j3c-spatial", &sr), XJ_OK);
    size_t snd, snj, snc;
    EXPECT(xj_spatial_robot_sizes(sr, &snd, &snj, &snc), XJ_OK);
    TRUE(snd == 5 && snj == 4 && snc == 3);
    double sq[5] = {0}, sv[5] = {0}, sa_[5], see[3], sf3[3] = {10, 10, 10};
    EXPECT(xj_spatial_robot_evaluate(sr, sq, 4, sv, 5, see, 3, NULL, 0), XJ_ERR_SIZE);
    TRUE(message_has("q") && message_has("expected 5"));
    EXPECT(xj_spatial_robot_evaluate(sr, sq, 5, sv, 5, see, 3, NULL, 0), XJ_OK);
    EXPECT(xj_spatial_robot_forward_dynamics(sr, sq, 5, sv, 5, sf3, 2, 0.0, sa_, 5), XJ_ERR_SIZE);
    EXPECT(xj_spatial_robot_forward_dynamics(sr, sq, 5, sv, 5, sf3, 3, NAN, sa_, 5), XJ_ERR_NON_FINITE);
    EXPECT(xj_spatial_robot_rk4_step(sr, sq, 5, sv, 5, sf3, 3, 0.0, -1e-3), XJ_ERR_INVALID);
    EXPECT(xj_spatial_controller_new(sr, "pctc", "x,y", 10.0, 10.0, 92.3, &sc), XJ_ERR_INVALID); /* 3 outputs needed */
    TRUE(message_has("outputs"));
    EXPECT(xj_spatial_controller_new(sr, "pctc", "x,y,w", 10.0, 10.0, 92.3, &sc), XJ_ERR_INVALID);
    EXPECT(xj_spatial_controller_new(sr, "admittance", "x,y,z", 10.0, 10.0, 92.3, &sc), XJ_ERR_INVALID);
    EXPECT(xj_spatial_controller_new(sr, "pctc", "x,y,z", 10.0, 10.0, NAN, &sc), XJ_ERR_INVALID);
    EXPECT(xj_spatial_controller_new(NULL, "pctc", "x,y,z", 10.0, 10.0, 92.3, &sc), XJ_ERR_NULL);
    EXPECT(xj_spatial_controller_new(sr, "pctc", "psi,xl,yl", 10.0, 10.0, INFINITY, &sc), XJ_OK);
    double sr3[3] = {0}, sf_out[3], stau;
    EXPECT(xj_spatial_controller_step(sc, sq, 5, sv, 5, sr3, sr3, sr3, 2, 1e-3, sf_out, 3, &stau), XJ_ERR_SIZE);
    EXPECT(xj_spatial_controller_step(sc, sq, 5, sv, 5, sr3, sr3, sr3, 3, 1e-3, sf_out, 3, NULL), XJ_ERR_NULL);
    EXPECT(xj_spatial_controller_free(sc), XJ_OK);
    EXPECT(xj_spatial_controller_free(NULL), XJ_OK);
    EXPECT(xj_spatial_robot_free(sr), XJ_OK);

    /* ---- analyses and the closed-loop run (the entries the MEX gateway uses) ---- */
    {
        double fa[4] = {0.1, -0.1, 0.2, 0.0}, fv[4] = {0.3, 0.0, -0.2, 0.1}, ften[3] = {20.0, 30.0, 25.0};
        double fnan[3] = {20.0, NAN, 25.0}, fneg[3] = {20.0, -1.0, 25.0}, acc[4], m16[16], z12[12], d4[4];
        EXPECT(xj_robot_forward_dynamics(robot, fa, 4, fv, 4, ften, 3, NULL, 0, acc, 4), XJ_OK);
        /* against the getters of the same evaluation: M alpha_ddot + d = Z f */
        EXPECT(xj_robot_mass_matrix(robot, m16, 16), XJ_OK);
        EXPECT(xj_robot_cable_matrix(robot, z12, 12), XJ_OK);
        EXPECT(xj_robot_bias(robot, d4, 4), XJ_OK);
        double worst = 0.0;
        for (int i = 0; i < 4; i++) {
            double r = d4[i];
            for (int j = 0; j < 4; j++) r += m16[4 * i + j] * acc[j];
            for (int k = 0; k < 3; k++) r -= z12[3 * i + k] * ften[k];
            if (fabs(r) > worst) worst = fabs(r);
        }
        TRUE(worst < 1e-9);
        EXPECT(xj_robot_forward_dynamics(robot, fa, 4, fv, 4, fnan, 3, NULL, 0, acc, 4), XJ_ERR_NON_FINITE);
        EXPECT(xj_robot_forward_dynamics(robot, fa, 4, fv, 4, fneg, 3, NULL, 0, acc, 4), XJ_ERR_INVALID);
        EXPECT(xj_robot_forward_dynamics(robot, fa, 4, fv, 4, ften, 2, NULL, 0, acc, 4), XJ_ERR_SIZE);
        EXPECT(xj_robot_forward_dynamics(robot, fa, 4, fv, 4, ften, 3, ften, 1, acc, 4), XJ_ERR_SIZE);
        EXPECT(xj_robot_forward_dynamics(robot, fa, 4, fv, 4, ften, 3, NULL, 0, NULL, 4), XJ_ERR_NULL);

        /* the rest pose: no tension, the bias (springs, gravity) vanishes there */
        double rest[4], rest_residual = -1.0, zero4[4] = {0};
        EXPECT(xj_robot_rest_pose(robot, NULL, 0, rest, 4, &rest_residual), XJ_OK);
        EXPECT(xj_robot_evaluate(robot, rest, 4, zero4, 4), XJ_OK);
        EXPECT(xj_robot_bias(robot, d4, 4), XJ_OK);
        TRUE(rest_residual >= 0.0 && rest_residual < 1e-8 && fabs(d4[0]) < 1e-8 && fabs(d4[3]) < 1e-8);
        EXPECT(xj_robot_rest_pose(robot, fa, 3, rest, 4, NULL), XJ_ERR_SIZE);
        EXPECT(xj_robot_rest_pose(robot, bad, 4, rest, 4, NULL), XJ_ERR_NON_FINITE);
        EXPECT(xj_robot_rest_pose(robot, NULL, 0, rest, 3, NULL), XJ_ERR_SIZE);

        /* the tension distribution: A f = gamma, the lowest cable at its bound */
        double ta[6] = {1.0, -1.0, 0.0, 0.0, 1.0, -1.0}, tg[2] = {0.5, -0.2}, tl[3] = {10.0, 10.0, 10.0}, tu[3] = {10.3, 10.3, 10.3};
        double tf[3], lam = 0.0;
        int32_t tmin = -7;
        EXPECT(xj_distribute_tensions(ta, 6, 2, 3, tg, 2, tl, 3, NULL, 0, 0, XJ_TDA_CLOSED_FORM, tf, 3, &lam, &tmin), XJ_OK);
        TRUE(fabs(tf[0] - tf[1] - 0.5) < 1e-12 && fabs(tf[1] - tf[2] + 0.2) < 1e-12);
        TRUE(tmin >= 0 && tmin < 3 && fabs(tf[tmin] - 10.0) < 1e-9 && tf[0] >= 10.0 - 1e-9 && tf[1] >= 10.0 - 1e-9 && tf[2] >= 10.0 - 1e-9);
        EXPECT(xj_distribute_tensions(ta, 6, 2, 3, tg, 2, tl, 3, NULL, 0, 0, XJ_TDA_QP, tf, 3, &lam, &tmin), XJ_OK);
        TRUE(isnan(lam) && fabs(tf[0] - tf[1] - 0.5) < 1e-6);
        EXPECT(xj_distribute_tensions(ta, 6, 2, 3, tg, 2, tl, 3, tu, 3, 0, XJ_TDA_AUTO, tf, 3, &lam, &tmin), XJ_ERR_INFEASIBLE);
        EXPECT(xj_distribute_tensions(ta, 6, 2, 3, tg, 2, tl, 3, NULL, 0, 0, 7, tf, 3, &lam, &tmin), XJ_ERR_INVALID);
        EXPECT(xj_distribute_tensions(ta, 6, 2, 3, tg, 2, tl, 3, NULL, 0, 1, XJ_TDA_QP, tf, 3, &lam, &tmin), XJ_ERR_INVALID);
        EXPECT(xj_distribute_tensions(ta, 5, 2, 3, tg, 2, tl, 3, NULL, 0, 0, XJ_TDA_AUTO, tf, 3, &lam, &tmin), XJ_ERR_SIZE);
        EXPECT(xj_distribute_tensions(ta, 0, 0, 3, tg, 2, tl, 3, NULL, 0, 0, XJ_TDA_AUTO, tf, 3, &lam, &tmin), XJ_ERR_INVALID);
        EXPECT(xj_distribute_tensions(ta, 6, 2, 3, nan2, 2, tl, 3, NULL, 0, 0, XJ_TDA_AUTO, tf, 3, NULL, NULL), XJ_ERR_NON_FINITE);

        /* the time-optimal path: this robot has joint viscous friction (refused by name); NULLs */
        double wp[8] = {0.0, 0.0, 0.0, 0.0, 0.1, -0.1, 0.1, 0.0}, tlo[3] = {10.0, 10.0, 10.0}, thi[3] = {90.0, 90.0, 90.0};
        double dur = -1.0, tt[50];
        EXPECT(xj_time_optimal(robot, wp, 8, NULL, 0, 50, tlo, 3, thi, 3, NULL, 0, NULL, 0, &dur, tt, 50, NULL, 0, NULL, 0, NULL, 0),
               XJ_ERR_INVALID);
        EXPECT(xj_time_optimal(NULL, wp, 8, NULL, 0, 50, tlo, 3, thi, 3, NULL, 0, NULL, 0, &dur, tt, 50, NULL, 0, NULL, 0, NULL, 0),
               XJ_ERR_NULL);
        EXPECT(xj_time_optimal(robot, wp, 8, NULL, 0, 50, tlo, 3, thi, 3, NULL, 0, NULL, 0, NULL, tt, 50, NULL, 0, NULL, 0, NULL, 0),
               XJ_ERR_NULL);
        EXPECT(xj_time_optimal(robot, wp, 7, NULL, 0, 50, tlo, 3, thi, 3, NULL, 0, NULL, 0, &dur, tt, 50, NULL, 0, NULL, 0, NULL, 0),
               XJ_ERR_INVALID);
        EXPECT(xj_time_optimal(robot, wp, 8, NULL, 0, 50, tlo, 3, thi, 3, NULL, 0, NULL, 0, &dur, tt, 49, NULL, 0, NULL, 0, NULL, 0),
               XJ_ERR_SIZE);
        TRUE(dur == -1.0);

        /* a PCTC at an equilibrium: its outputs, the linearised loop, the closed form */
        XjController *lc = NULL;
        EXPECT(xj_controller_from_toml(robot, "kind = \"pctc\"\noutputs = \"xy\"\nomega = 12.0", &lc), XJ_OK);
        char outs[8];
        EXPECT(xj_controller_outputs(lc, outs, sizeof outs), XJ_OK);
        TRUE(strcmp(outs, "xy") == 0);
        EXPECT(xj_controller_outputs(lc, outs, 2), XJ_ERR_SIZE);
        EXPECT(xj_controller_outputs(lc, NULL, 8), XJ_ERR_NULL);
        XjTarget lt[2] = {{XJ_TARGET_X, 0, -0.2}, {XJ_TARGET_Y, 0, 0.25}};
        double la[4], lf[3], lres, lq[2] = {-0.2, 0.25}, lz[2] = {0.0, 0.0}, ls[2] = {0.0, 0.0};
        uint32_t lmin;
        EXPECT(xj_robot_equilibrium(robot, lt, 2, 10.0, NULL, 0, NULL, 0, la, 4, lf, 3, &lmin, &lres), XJ_OK);
        XjControllerSizes lsz;
        EXPECT(xj_controller_sizes(lc, &lsz), XJ_OK);
        TRUE(lsz.n_state == 2);
        enum { NX = 10 };
        double A[NX * NX], Ac[NX * NX];
        EXPECT(xj_controller_linearize(lc, robot, la, 4, ls, 2, lq, lz, lz, 2, NULL, 0, NULL, 0, 1e-6, A, NX * NX), XJ_OK);
        EXPECT(xj_controller_linearize_closed_form(lc, robot, la, 4, lf, 3, Ac, NX * NX), XJ_OK);
        /* the kinematic rows (d alpha / dt = alpha_dot) and the two linearisations agree */
        double kin = 0.0, gap = 0.0, scale = 0.0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < NX; j++) kin = fmax(kin, fabs(A[i * NX + j] - (j == 4 + i ? 1.0 : 0.0)));
        for (int k = 0; k < NX * NX; k++) {
            gap = fmax(gap, fabs(A[k] - Ac[k]));
            scale = fmax(scale, fabs(Ac[k]));
        }
        TRUE(kin < 1e-6 && gap < 1e-4 * scale);
        EXPECT(xj_controller_linearize(lc, robot, la, 4, ls, 2, lq, lz, lz, 2, NULL, 0, NULL, 0, 0.0, A, NX * NX), XJ_ERR_INVALID);
        EXPECT(xj_controller_linearize(lc, robot, la, 4, ls, 1, lq, lz, lz, 2, NULL, 0, NULL, 0, 1e-6, A, NX * NX), XJ_ERR_SIZE);
        EXPECT(xj_controller_linearize(lc, robot, la, 4, ls, 2, lq, lz, lz, 2, NULL, 0, NULL, 0, 1e-6, A, 99), XJ_ERR_SIZE);
        EXPECT(xj_controller_linearize(lc, robot, alpha, 4, ls, 2, lq, lz, lz, 2, NULL, 0, NULL, 0, 1e-6, A, NX * NX),
               XJ_ERR_INVALID); /* not an equilibrium of the loop */
        EXPECT(xj_controller_linearize(lc, (XjRobot *)lc, la, 4, ls, 2, lq, lz, lz, 2, NULL, 0, NULL, 0, 1e-6, A, NX * NX),
               XJ_ERR_HANDLE);
        EXPECT(xj_controller_linearize_closed_form(lc, robot, la, 4, lf, 2, Ac, NX * NX), XJ_ERR_SIZE);

        /* a stability map over the two metamodules' reduced angles */
        double axv[5] = {-0.3, 0.0, 0.3, -0.2, 0.2}, mr[6], dj[6], mal[24];
        size_t axl[2] = {3, 2}, axl1[1] = {5};
        uint8_t mf[6], mst[6];
        EXPECT(xj_stability_map(robot, lc, axv, 5, axl, 2, 10.0, 1, 1, 0, mr, mf, dj, mst, 6, mal, 24), XJ_OK);
        int consistent = 1;
        for (int k = 0; k < 6; k++) consistent &= mst[k] <= 4 && (mf[k] == (mst[k] == 0)) && (isnan(mr[k]) == !mf[k]);
        TRUE(consistent);
        EXPECT(xj_stability_map(robot, lc, axv, 5, axl1, 1, 10.0, 1, 1, 0, mr, mf, dj, mst, 5, mal, 20), XJ_ERR_INVALID);
        EXPECT(xj_stability_map(robot, lc, axv, 5, axl, 2, 10.0, 1, 1, 0, mr, mf, dj, mst, 5, mal, 24), XJ_ERR_SIZE);
        EXPECT(xj_stability_map(robot, lc, axv, 4, axl, 2, 10.0, 1, 1, 0, mr, mf, dj, mst, 6, mal, 24), XJ_ERR_SIZE);
        EXPECT(xj_stability_map(robot, lc, axv, 5, NULL, 2, 10.0, 1, 1, 0, mr, mf, dj, mst, 6, mal, 24), XJ_ERR_NULL);
        EXPECT(xj_stability_map(robot, lc, axv, 5, axl, 2, nan, 1, 1, 0, mr, mf, dj, mst, 6, mal, 24), XJ_ERR_NON_FINITE);

        /* the closed-loop run: 0.2 s holding the equilibrium */
        double ee0[3];
        EXPECT(xj_robot_evaluate(robot, la, 4, zero4, 4), XJ_OK);
        EXPECT(xj_robot_end_effector(robot, ee0, 3), XJ_OK);
        XjTrajectory *lt_hold = NULL;
        EXPECT(xj_trajectory_new(ee0, 2, &lt_hold), XJ_OK);
        XjSimOptions so;
        EXPECT(xj_sim_options_default(NULL), XJ_ERR_NULL);
        EXPECT(xj_sim_options_default(&so), XJ_OK);
        TRUE(so.control_period == 1e-3 && so.substeps == 10 && so.wall == NULL && so.has_user_force == 0);
        so.duration = 0.2;
        XjRun *run = (XjRun *)&buf;
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 4, &so, NULL), XJ_ERR_NULL);
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 3, &so, &run), XJ_ERR_SIZE);
        TRUE(run == NULL);
        EXPECT(xj_simulate(robot, lc, NULL, NULL, 0, la, 4, &so, &run), XJ_ERR_NULL);
        EXPECT(xj_simulate(robot, lc, (XjTrajectory *)robot, NULL, 0, la, 4, &so, &run), XJ_ERR_HANDLE);
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 4, NULL, &run), XJ_ERR_NULL);
        so.duration = nan;
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 4, &so, &run), XJ_ERR_NON_FINITE);
        so.duration = 0.2;
        so.substeps = 0;
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 4, &so, &run), XJ_ERR_INVALID);
        so.substeps = 10;
        so.plant.cables = 9;
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 4, &so, &run), XJ_ERR_INVALID);
        so.plant.cables = XJ_CABLES_RIGID;
        EXPECT(xj_simulate(robot, lc, lt_hold, NULL, 0, la, 4, &so, &run), XJ_OK);
        size_t rows = 0, width = 0;
        int32_t stopped = -1;
        EXPECT(xj_run_rows(run, &rows, &stopped, NULL, NULL, 0), XJ_OK);
        TRUE(rows == 200 && stopped == 0);
        EXPECT(xj_run_width(run, "alpha", &width), XJ_OK);
        TRUE(width == 4);
        static double series[800];
        EXPECT(xj_run_series(run, "alpha", series, 800), XJ_OK);
        double drift = 0.0;
        for (size_t k = 0; k < rows; k++)
            for (int i = 0; i < 4; i++) drift = fmax(drift, fabs(series[4 * k + i] - la[i]));
        TRUE(drift < 1e-6); /* held at the equilibrium */
        EXPECT(xj_run_series(run, "t", series, 200), XJ_OK);
        TRUE(series[0] == 0.0 && fabs(series[199] - 0.199) < 1e-12);
        EXPECT(xj_run_series(run, "alpha", series, 799), XJ_ERR_SIZE);
        EXPECT(xj_run_series(run, "no_such_series", series, 200), XJ_ERR_INVALID);
        EXPECT(xj_run_width(run, NULL, &width), XJ_ERR_NULL);
        EXPECT(xj_run_free(run), XJ_OK);
        EXPECT(xj_run_free(run), XJ_ERR_HANDLE);
        EXPECT(xj_run_rows(run, &rows, NULL, NULL, NULL, 0), XJ_ERR_HANDLE);
        EXPECT(xj_run_free(NULL), XJ_OK);
        EXPECT(xj_trajectory_free(lt_hold), XJ_OK);
        EXPECT(xj_controller_free(lc), XJ_OK);
    }

    /* ---- handles that are not live: freed, freed twice, of another kind (XJ_ERR_HANDLE, no UB) ---- */
    XjRobot *gone = NULL;
    EXPECT(xj_robot_chain(3, 3, &gone), XJ_OK);
    EXPECT(xj_robot_free(gone), XJ_OK);
    EXPECT(xj_robot_free(gone), XJ_ERR_HANDLE); /* a double free */
    TRUE(message_has("not a live handle"));
    EXPECT(xj_robot_sizes(gone, &n, &nc, &no), XJ_ERR_HANDLE); /* a use after free */
    EXPECT(xj_robot_last_error(gone, buf, sizeof buf), XJ_ERR_HANDLE);
    EXPECT(xj_plant_free((XjPlant *)robot), XJ_ERR_HANDLE); /* a robot freed as a plant: not freed */
    TRUE(message_has("another kind"));
    EXPECT(xj_robot_sizes((XjRobot *)plant, &n, &nc, &no), XJ_ERR_HANDLE); /* a plant used as a robot */
    EXPECT(xj_robot_sizes(robot, &n, &nc, &no), XJ_OK);                     /* both untouched */

    /* the handles still work after all these errors; free them */
    EXPECT(STEP(ctrl, sa, 4, sad, 4, sf, 2, q, qd, qdd, 2, NULL, 0, 1e-3, f, 3), XJ_OK);
    EXPECT(xj_sensors_free(sensors), XJ_OK);
    EXPECT(xj_sensors_free(NULL), XJ_OK);
    EXPECT(xj_plant_free(plant), XJ_OK);
    EXPECT(xj_plant_free(NULL), XJ_OK);
    EXPECT(xj_controller_free(ctrl), XJ_OK);
    EXPECT(xj_robot_free(robot), XJ_OK);

    printf("abi_errors: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
