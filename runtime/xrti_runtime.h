/* The bare-metal runtime's interface: HTIF exit and host files, uncleared memory, traps, secondary harts. */
#ifndef XRTI_RUNTIME_H
#define XRTI_RUNTIME_H

#include <stddef.h>
#include <stdint.h>

/* What xrti_trap receives: the interrupted registers and the trap CSRs. */
struct xrti_trap_frame {
    uintptr_t x[32];
    uintptr_t mepc, mcause, mtval, padding;
};

/* Called on every trap; mepc in the frame is where execution resumes. The default prints
 * the trap and exits with 128 + mcause. Programs that expect traps define their own. */
void xrti_trap(struct xrti_trap_frame *frame);

/* Entry point of harts other than 0 (spike -p2 ...); the default parks the hart. Only hart 0
 * may use HTIF (printf, files, exit). */
void xrti_secondary_main(unsigned long hartid);

/* Files on the host, through HTIF system calls; negative on error. main(argc, argv) receives
 * the arguments given after the ELF on Spike's command line (argv[0] is the ELF). */
int xrti_host_create(const char *path);
int xrti_host_open(const char *path);
long xrti_host_read(int fd, void *buf, size_t len);
long xrti_host_read_all(int fd, void *buf, size_t len); /* until len bytes or end of file: the bytes read */
long xrti_host_write(int fd, const void *buf, size_t len);
/* The batch programs' loop: every record of in, `chunk` at a time into inputs, through
 * each(input, output), the chunk's outputs written to out. Returns the records done, or
 * XRTI_HOST_PARTIAL_RECORD (in is not a whole number of records; the earlier chunks are written)
 * or XRTI_HOST_WRITE_FAILED. */
enum { XRTI_HOST_PARTIAL_RECORD = -1, XRTI_HOST_WRITE_FAILED = -2 };
long xrti_host_each_record(int in, int out, void *inputs, size_t input_size, void *outputs, size_t output_size,
                           size_t chunk, void (*each)(const void *input, void *output));
int xrti_host_close(int fd);

/* `size` bytes for the rest of the run, 16-byte aligned and not cleared; 0 if the heap is full.
 * For buffers a program fills itself (a scene read from a file): picolibc's malloc clears every
 * block it returns, millions of instructions for a mesh-sized buffer. Never freed. */
void *xrti_alloc(size_t size);

#endif
