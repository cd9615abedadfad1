/* A torque loop in C around taskilc's controller, as a robot driver would run it.
 *
 *   replay EXPERIMENT [FEEDFORWARD.csv] < readings > torques
 *
 * EXPERIMENT is an experiment file or a built-in name (rate-1000, lissajous, ...);
 * FEEDFORWARD.csv a feedforward that `taskilc learn` wrote (default: zeros, the first
 * trial). Each line of stdin is one tick: t q1..qn qdot1..qdotn (s, rad, rad/s); each line of
 * stdout the torques u1..un (N m), or "error CODE MESSAGE" for a refused reading, whose
 * torques are zero. A real driver calls taskilc_controller_torque from its 1 kHz loop the
 * same way: no allocation, no lock, bounded time.
 *
 * Build (from the repository's root, after `cargo build --release -p taskilc-ffi`):
 *   cc -O2 -Icrates/taskilc-ffi/include examples/c/replay.c \
 *      target/release/libtaskilc_ffi.a -lm -lpthread -ldl -o replay
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "taskilc.h"

#define MAX_JOINTS 16

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s EXPERIMENT [FEEDFORWARD.csv] < readings\n", argv[0]);
        return 2;
    }
    TaskilcController *c = taskilc_controller_from_file(argv[1]);
    if (c == NULL) {
        /* not a file: a built-in experiment? */
        char file_error[512];
        snprintf(file_error, sizeof file_error, "%s", taskilc_last_error());
        c = taskilc_controller_from_preset(argv[1]);
        if (c == NULL) {
            fprintf(stderr, "error: %s\n", file_error);
            return 2;
        }
    }
    if (argc > 2 && taskilc_controller_load_feedforward(c, argv[2]) != TASKILC_OK) {
        fprintf(stderr, "error: %s\n", taskilc_controller_message(c));
        taskilc_controller_free(c);
        return 2;
    }
    size_t n = taskilc_controller_dof(c);
    if (n > MAX_JOINTS) {
        fprintf(stderr, "error: %zu joints, more than this example's %d\n", n, MAX_JOINTS);
        taskilc_controller_free(c);
        return 2;
    }
    double t, q[MAX_JOINTS], qdot[MAX_JOINTS], u[MAX_JOINTS];
    long ticks = 0;
    while (scanf("%lf", &t) == 1) {
        int read = 0;
        for (size_t i = 0; i < n; i++) read += scanf("%lf", &q[i]) == 1;
        for (size_t i = 0; i < n; i++) read += scanf("%lf", &qdot[i]) == 1;
        if (read != (int)(2 * n)) {
            fprintf(stderr, "error: a reading without t and %zu numbers\n", 2 * n);
            taskilc_controller_free(c);
            return 2;
        }
        TaskilcStatus status = taskilc_controller_torque(c, t, q, qdot, n, u);
        if (status != TASKILC_OK) {
            printf("error %d %s\n", (int)status, taskilc_controller_message(c));
            continue;
        }
        for (size_t i = 0; i < n; i++) {
            printf(i + 1 < n ? "%.17g " : "%.17g\n", u[i]);
        }
        ticks++;
    }
    fprintf(stderr, "%ld ticks of %zu joints at a period of %g s\n", ticks, n,
            taskilc_controller_period_s(c));
    taskilc_controller_free(c);
    return 0;
}
