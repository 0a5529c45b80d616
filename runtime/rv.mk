# Flags for bare-metal RISC-V programs on Spike, in one place: the top Makefile includes this
# file and xrti.sim.toolchain runs it. Standalone:
#   make -f runtime/rv.mk program XLEN=rv64 OUT=prog.elf SRCS="prog.c" [RV_OPT=-O0] [CFLAGS_EXTRA=...]
XRTI_ROOT ?= $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/..)
RV_CC ?= riscv64-unknown-elf-gcc
comma := ,
# $(call rv_arch,MARCH,MABI): the compiler's -march and -mabi for a program.
rv_arch = -march=$(1) -mabi=$(2)$(if $(XRTI_BINUTILS), -Wa$(comma)-march=$(1)_xrti1p0_xrtibvh1p0_xrtitrace1p0)
RV_ARCH_rv32 := $(call rv_arch,rv32imfc,ilp32f)
RV_ARCH_rv64 := $(call rv_arch,rv64gc,lp64d)
RV_OPT ?= -O2
RV_CFLAGS = $(RV_OPT) -g -mcmodel=medany -Wall -Wextra -Werror --specs=picolibc.specs \
  -I$(XRTI_ROOT)/runtime -I$(XRTI_ROOT)/intrinsics -I$(XRTI_ROOT)/core
RV_LDFLAGS = -nostartfiles -T $(XRTI_ROOT)/runtime/link.ld -Wl,--no-warn-rwx-segments
# XRTI_BINUTILS=<prefix printed by binutils-patch/build.sh>: the patched assembler and linker,
# and the headers' mnemonics (rti.h, rti2.h, rtitrace.h) instead of .insn, with every family enabled. Only
# the assembler's -march names them (rv_arch): in GCC's, an x extension defeats multilib
# selection (rv32 would link rv64 libraries). GCC's .attribute arch would override the
# assembler's, so it is off and gas records its own -march in Tag_RISCV_arch.
ifdef XRTI_BINUTILS
RV_CFLAGS += -B$(XRTI_BINUTILS)/riscv64-unknown-elf/bin/ -DXRTI_ASM_MNEMONICS -mno-riscv-attribute
endif
RUNTIME_SRC := $(XRTI_ROOT)/runtime/crt0.S $(XRTI_ROOT)/runtime/htif.c
RUNTIME_DEPS := $(RUNTIME_SRC) $(XRTI_ROOT)/runtime/link.ld $(XRTI_ROOT)/runtime/xrti_runtime.h $(XRTI_ROOT)/intrinsics/rti.h

.PHONY: program
program:
	@test -n "$(XLEN)" -a -n "$(OUT)" -a -n "$(SRCS)" || { echo "usage: make -f runtime/rv.mk program XLEN=rv32|rv64 OUT=... SRCS=..."; exit 2; }
	$(RV_CC) $(RV_ARCH_$(XLEN)) $(RV_CFLAGS) $(CFLAGS_EXTRA) $(RV_LDFLAGS) -o $(OUT) $(RUNTIME_SRC) $(SRCS)
