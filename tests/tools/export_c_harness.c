/* The firmware side of `ariadne-model export-c`: an exported model array,
 * linked in, loaded in place through the C API (ariadne.h). Compiled by
 * tests/tools/export_c_test.cc as C99, C11 and C++ together with the exported
 * model_data.c, with -DARIADNE_MODEL=SYMBOL -DARIADNE_MODEL_SIZE=SYMBOL_size.
 *
 * Usage: export_c_harness MODEL.ariadne (the file that was exported). Exits 0
 * when the array holds the file's bytes, is 64-byte aligned, and
 * ariadne_planner_create() builds a planner on it; else 1, saying why. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../c_check.h"
#include "ariadne/ariadne.h"
#include "model_data.h"

/* The file's bytes in *out (malloc'd) and their count; 0 if unreadable. */
static size_t ReadFile(const char* path, unsigned char** out) {
  FILE* f = fopen(path, "rb");
  long size = -1;
  *out = NULL;
  if (f == NULL) return 0;
  if (fseek(f, 0, SEEK_END) == 0) size = ftell(f);
  if (size > 0 && fseek(f, 0, SEEK_SET) == 0) {
    *out = (unsigned char*)malloc((size_t)size);
    if (*out != NULL && fread(*out, 1, (size_t)size, f) != (size_t)size) {
      free(*out);
      *out = NULL;
    }
  }
  fclose(f);
  return *out == NULL ? 0 : (size_t)size;
}

int main(int argc, char** argv) {
  unsigned char* file = NULL;
  size_t file_size = 0;
  ariadne_config config = ariadne_default_config();
  size_t arena_bytes = 0;
  void* arena = NULL;
  ariadne_planner* planner = NULL;
  const char* error = "not called";
  int width = 0;
  int height = 0;

  if (argc != 2) {
    fprintf(stderr, "usage: export_c_harness MODEL.ariadne\n");
    return 2;
  }
  file_size = ReadFile(argv[1], &file);
  CHECK(file_size > 0);
  CHECK(ARIADNE_MODEL_SIZE == file_size);
  CHECK(file != NULL && ARIADNE_MODEL_SIZE == file_size &&
        memcmp(ARIADNE_MODEL, file, file_size) == 0);
  CHECK((uintptr_t)ARIADNE_MODEL % 64 == 0);

  /* In place: the array itself is the model buffer the planner reads. */
  CHECK(ariadne_planner_arena_size(ARIADNE_MODEL, ARIADNE_MODEL_SIZE, &config, &arena_bytes,
                                   &error) == ARIADNE_OK);
  if (arena_bytes > 0) arena = malloc(arena_bytes);
  CHECK(arena != NULL);
  if (arena != NULL) {
    CHECK(ariadne_planner_create(ARIADNE_MODEL, ARIADNE_MODEL_SIZE, &config, arena, arena_bytes,
                                 &planner, &error) == ARIADNE_OK);
    CHECK(planner != NULL);
    CHECK(ariadne_planner_map_size(planner, &width, &height) == ARIADNE_OK);
    CHECK(width > 0 && height > 0);
    ariadne_planner_destroy(planner);
  }
  free(arena);
  free(file);
  if (g_failures > 0) {
    fprintf(stderr, "%d checks failed; the C API's last message: %s\n", g_failures, error);
    return 1;
  }
  printf("loaded in place: %lu bytes, map %d x %d\n", (unsigned long)file_size, width, height);
  return 0;
}
