/* Edge coverage for AFL++ from GCC's own instrumentation (-fsanitize-coverage=trace-pc).
 *
 * Debian 12's afl-g++-fast (the AFL++ GCC plugin) refuses the GCC it ships beside ("GCC and
 * plugin have incompatible versions"), and the classic afl-g++ has no persistent mode, which
 * costs about 7 ms of fork and page faults per input on the 2-core VM. GCC can call
 * __sanitizer_cov_trace_pc() at every basic block by itself; this file turns those calls into
 * AFL's edge map (hash of the block address, xor with the previous block, as afl-as does)
 * and links with AFL++'s runtime (afl-compiler-rt.o: fork server, persistent loop, shared
 * map). It must itself be built without the coverage flag. */
#include <stdint.h>

extern uint8_t* __afl_area_ptr;          /* afl-compiler-rt: the shared map (a dummy before init) */
extern __thread uint32_t __afl_prev_loc[]; /* afl-compiler-rt: reset at each persistent iteration */

void __sanitizer_cov_trace_pc(void) {
  uintptr_t pc = (uintptr_t)__builtin_return_address(0);
  uint32_t cur = (uint32_t)((pc ^ (pc >> 17)) * 0x9E3779B1u) >> 16; /* 16 bits: the 64 KiB map */
  __afl_area_ptr[cur ^ __afl_prev_loc[0]]++;
  __afl_prev_loc[0] = cur >> 1;
}
