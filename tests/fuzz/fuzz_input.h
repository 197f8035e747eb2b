/*
 * The fuzz input as a file, for loaders that take a path: the bytes live in a
 * memfd (RAM, no disk traffic per run), reached through a symlink in a private
 * temporary folder so that the path ends in the extension the loader dispatches
 * on (.ini, .png, .asc). Nothing is added to the public API for fuzzing.
 */
#ifndef LF_FUZZ_INPUT_H
#define LF_FUZZ_INPUT_H

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

static int fuzz_fd = -1;
static char fuzz_dir[512];
static char fuzz_path[640];

static void fuzz_input_cleanup(void)
{
    if (fuzz_path[0])
        unlink(fuzz_path);
    if (fuzz_dir[0])
        rmdir(fuzz_dir);
}

/* The path of the input file, named NAME (e.g. "in.png"); made on the first call. */
static const char *fuzz_input_path(const char *name)
{
    if (fuzz_fd >= 0)
        return fuzz_path;
    const char *t = getenv("TMPDIR");
    int n = snprintf(fuzz_dir, sizeof fuzz_dir, "%s/lavaflow-fuzz-XXXXXX", t && *t ? t : "/tmp");
    fuzz_fd = memfd_create("lavaflow-fuzz", 0);
    if (n <= 0 || (size_t)n >= sizeof fuzz_dir || fuzz_fd < 0 || !mkdtemp(fuzz_dir)) {
        fprintf(stderr, "fuzz: cannot make the input file: %s\n", strerror(errno));
        abort();
    }
    char target[64];
    snprintf(target, sizeof target, "/proc/%ld/fd/%d", (long)getpid(), fuzz_fd);
    snprintf(fuzz_path, sizeof fuzz_path, "%s/%s", fuzz_dir, name);
    if (symlink(target, fuzz_path)) {
        fprintf(stderr, "fuzz: symlink %s: %s\n", fuzz_path, strerror(errno));
        abort();
    }
    atexit(fuzz_input_cleanup);
    return fuzz_path;
}

/* Replaces the file's contents with data[0, size). */
static void fuzz_input_write(const uint8_t *data, size_t size)
{
    if (ftruncate(fuzz_fd, 0) || (size && pwrite(fuzz_fd, data, size, 0) != (ssize_t)size)) {
        fprintf(stderr, "fuzz: writing the input: %s\n", strerror(errno));
        abort();
    }
}

/* An error message must be one non-empty line: the CLI prints it as its last line.
 * "(null)" not copied from the input is glibc printing a NULL %s argument, which
 * is undefined behaviour. */
static void fuzz_check_error_line(const char *err, const uint8_t *data, size_t size)
{
    if (!err[0] || strchr(err, '\n') ||
        (strstr(err, "(null)") && !memmem(data, size, "(null)", 6))) {
        fprintf(stderr, "fuzz: error message is not one line: '%s'\n", err);
        abort();
    }
}

#endif
