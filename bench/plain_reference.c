// The plain step's source, included whole so that its file-local functions are called
// here as its own main loop calls them; its main is renamed out of the way. Built with
// the library's compiler options (bench/CMakeLists.txt), so the two are compared on the
// same footing.
#define main plain_step_main
#include PLAIN_STEP_SOURCE
#undef main

#include "plain_reference.h"

static St plain_s, plain_k1, plain_k2, plain_k3, plain_k4, plain_tmp;

void plain_reference_start(int n) {
  N = n;
  memset(&plain_s, 0, sizeof plain_s);
  for (int i = 0; i < N; i++) {  // the plain program's own starting point
    m[i] = 0.75;
    l[i] = 1.0;
    double a = 2 * M_PI * i / N, q[3] = {-0.45 * cos(a), -0.45 * sin(a), -0.893};
    double r = 1 / sqrt(dot(q, q));
    for (int k = 0; k < 3; k++) plain_s.q[i][k] = q[k] * r;
    plain_s.w[i][0] = 0.3 * sin(a);
    plain_s.w[i][1] = 0.3 * cos(a);
    plain_s.R[i][0] = plain_s.R[i][4] = plain_s.R[i][8] = 1;
    plain_s.W[i][0] = 0.2;
    plain_s.W[i][2] = 0.1;
    f[i] = 0;
    Mm[i][0] = Mm[i][1] = Mm[i][2] = 0;
  }
  project(&plain_s);
}

void plain_reference_step(double h) {
  St* s = &plain_s;
  rhs(s, &plain_k1);
  axpy(&plain_tmp, s, 0.5 * h, &plain_k1);
  rhs(&plain_tmp, &plain_k2);
  axpy(&plain_tmp, s, 0.5 * h, &plain_k2);
  rhs(&plain_tmp, &plain_k3);
  axpy(&plain_tmp, s, h, &plain_k3);
  rhs(&plain_tmp, &plain_k4);
  axpy(&plain_tmp, &plain_k1, 2.0, &plain_k2);
  axpy(&plain_tmp, &plain_tmp, 2.0, &plain_k3);
  axpy(&plain_tmp, &plain_tmp, 1.0, &plain_k4);
  axpy(s, s, h / 6.0, &plain_tmp);
  project(s);
}

double plain_reference_load_height(void) { return plain_s.xL[2]; }
