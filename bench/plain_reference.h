#pragma once
// A plain scalar C step of the same model, given to the build by PLAIN_STEP
// (bench/CMakeLists.txt): the yardstick bench_versus_plain holds the integrators against.
#ifdef __cplusplus
extern "C" {
#endif

// Its n vehicles at its own starting point, open loop (no thrust, no moment).
void plain_reference_start(int n);
// One step of h of its RK4 with re-normalisation, as its own main loop takes it.
void plain_reference_step(double h);
// A number of its state, so that the compiler keeps the steps.
double plain_reference_load_height(void);

#ifdef __cplusplus
}
#endif
