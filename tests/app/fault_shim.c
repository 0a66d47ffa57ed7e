/* Fault injection for the talkinghead executable (issue 22): an LD_PRELOAD library that makes
 * the n-th write() or writev() (what libstdc++ uses for large blocks) to a regular file fail with ENOSPC (TH_FAULT_WRITE_AT=n: disk full) or the
 * n-th rename()/renameat2() fail with EIO (TH_FAULT_RENAME_AT=n). When it injects a fault it
 * prints "fault-shim: injected" on stderr, so a test can tell "the run had fewer calls than n"
 * from "the run survived the fault". Test support only; never linked into talkinghead. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

static long counter(const char* name) {
  const char* v = getenv(name);
  return v ? atol(v) : 0;
}

static void announce(void) {
  static const char msg[] = "fault-shim: injected\n";
  ssize_t (*real)(int, const void*, size_t) = dlsym(RTLD_NEXT, "write");
  (void)real(2, msg, sizeof msg - 1);
}

static int failWrite(int fd) {
  static long calls;
  struct stat st;
  const long at = counter("TH_FAULT_WRITE_AT");
  if (at > 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ++calls == at) {
    announce();
    errno = ENOSPC;
    return 1;
  }
  return 0;
}

ssize_t write(int fd, const void* buf, size_t n) {
  static ssize_t (*real)(int, const void*, size_t);
  if (!real) real = dlsym(RTLD_NEXT, "write");
  if (failWrite(fd)) return -1;
  return real(fd, buf, n);
}

ssize_t writev(int fd, const struct iovec* iov, int count) {
  static ssize_t (*real)(int, const struct iovec*, int);
  if (!real) real = dlsym(RTLD_NEXT, "writev");
  if (failWrite(fd)) return -1;
  return real(fd, iov, count);
}

static int failRename(void) {
  static long calls;
  const long at = counter("TH_FAULT_RENAME_AT");
  if (at > 0 && ++calls == at) {
    announce();
    errno = EIO;
    return 1;
  }
  return 0;
}

int rename(const char* from, const char* to) {
  static int (*real)(const char*, const char*);
  if (!real) real = dlsym(RTLD_NEXT, "rename");
  if (failRename()) return -1;
  return real(from, to);
}

int renameat2(int olddirfd, const char* from, int newdirfd, const char* to, unsigned flags) {
  static int (*real)(int, const char*, int, const char*, unsigned);
  if (!real) real = dlsym(RTLD_NEXT, "renameat2");
  if (failRename()) return -1;
  return real(olddirfd, from, newdirfd, to, flags);
}
