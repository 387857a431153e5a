/* The check of the C tests (c_api/c_api_test.c, tools/export_c_harness.c):
 * a failed CHECK prints where and what, counts in g_failures and goes on;
 * main() returns nonzero when g_failures is. */
#ifndef ARIADNE_TESTS_C_CHECK_H_
#define ARIADNE_TESTS_C_CHECK_H_

#include <stdio.h>

static int g_failures = 0;

#define CHECK(cond)                                                            \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++g_failures;                                                            \
    }                                                                          \
  } while (0)

#endif /* ARIADNE_TESTS_C_CHECK_H_ */
