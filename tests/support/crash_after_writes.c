/* LD_PRELOAD shim for the crash-point test: the process dies (as by kill -9: no handler, no
 * flush) just before its CRASH_AFTER_WRITES-th write or pwrite to a file (descriptors above 2),
 * or, with CRASH_HALF_WRITE set, after writing the first half of it (a write cut short).
 * With CRASH_COUNT_FILE set it writes there how many such writes a whole run made. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static long limit = -1;
static int half = 0;
static long count = 0;
static const char* count_file = NULL;

__attribute__((constructor)) static void start(void) {
  const char* s = getenv("CRASH_AFTER_WRITES");
  if (s) limit = atol(s);
  count_file = getenv("CRASH_COUNT_FILE");
  half = getenv("CRASH_HALF_WRITE") != NULL;
}

__attribute__((destructor)) static void finish(void) {
  if (!count_file) return;
  FILE* f = fopen(count_file, "w");
  if (!f) return;
  fprintf(f, "%ld\n", count);
  fclose(f);
}

/* True when this write is the one to die at (after its first half, with CRASH_HALF_WRITE). */
static int dies_here(int fd) { return fd > 2 && ++count == limit; }

ssize_t pwrite(int fd, const void* buffer, size_t size, off_t offset) {
  static ssize_t (*real)(int, const void*, size_t, off_t) = NULL;
  if (!real) real = (ssize_t(*)(int, const void*, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
  if (dies_here(fd)) {
    if (half) real(fd, buffer, size / 2, offset);
    _exit(137);
  }
  return real(fd, buffer, size, offset);
}

ssize_t write(int fd, const void* buffer, size_t size) {
  static ssize_t (*real)(int, const void*, size_t) = NULL;
  if (!real) real = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
  if (dies_here(fd)) {
    if (half) real(fd, buffer, size / 2);
    _exit(137);
  }
  return real(fd, buffer, size);
}
