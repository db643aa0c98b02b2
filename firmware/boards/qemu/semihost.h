/* ARM semihosting calls QEMU answers with -semihosting-config enable=on,target=native. */
#ifndef SEMIHOST_H
#define SEMIHOST_H

#include <stdint.h>

void semihost_write0(const char *text);
/* SYS_EXIT_EXTENDED: QEMU exits with this status (SYS_EXIT cannot carry one on M-profile). */
__attribute__((noreturn)) void semihost_exit(uint32_t status);

#endif
