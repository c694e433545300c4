# The C core on its own: a static library and its test program.
CC ?= cc
CFLAGS ?= -std=c99 -O3 -Wall -Wextra -pedantic -pthread
BUILD ?= $(CURDIR)/build
# the ABI version is written once, in the Python binding
ABI := $(shell sed -n 's/^ABI_VERSION = \([0-9][0-9]*\)$$/\1/p' $(CURDIR)/../src/hexcpg/core/native.py)
CFLAGS += -DHX_ABI_VERSION=$(ABI)

SRC = hx_solver.c hx_methods.c hx_network.c hx_control.c hx_feedback.c hx_cosim.c hx_ik.c hx_step.c hx_abi.c
OBJ = $(SRC:%.c=$(BUILD)/%.o)

all: $(BUILD)/libhexcpg.a $(BUILD)/test_core

$(BUILD)/%.o: %.c hx_solver.h hx_kernels.h hx_network.h hx_control.h hx_feedback.h hx_cosim.h hx_ik.h hx_step.h hx_abi.h
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libhexcpg.a: $(OBJ)
	ar rcs $@ $^

$(BUILD)/test_core: tests/test_core.c $(BUILD)/libhexcpg.a
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE $< -L$(BUILD) -lhexcpg -lm -pthread -o $@

test: $(BUILD)/test_core
	$(BUILD)/test_core

clean:
	rm -rf $(BUILD)

.PHONY: all test clean
