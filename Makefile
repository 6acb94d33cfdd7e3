# sph-run: build, test, run. See README.md.
#   make            build bin/sph-run
#   make run        build and run the default scene (configs/dam_break_2d.yaml)
#   make test       build and run the test suite (cmocka, then the shell and Python tests)
#   make SANITIZE=1 test   the same under AddressSanitizer and UBSan (separate build folder)
#   make docs       regenerate docs/config.md from the schema tables
#   make format     clang-format the sources; make format-check fails if they are not
#   make validate   run the validation cases against their references (docs/validation.md)
#   make tradeoff   the speed-accuracy sweep (docs/accuracy.md)
#   make fuzz       each fuzz harness (tests/fuzz/) for FUZZ_SECONDS under libFuzzer, ASan
#                   and UBSan (clang; docs/development.md)
#   make test-slurm the Slurm batch script under a real one-node Slurm (root; docs/batch.md)

# GCC, unless CC is given: OpenMP through libgomp and GCC's warning set (with Debian's cc
# pointing at clang, as it does where gcc is not installed but clang is, the -Werror build
# stopped at clang's -Wformat-nonliteral). tools/setup.sh installs gcc.
ifeq ($(origin CC),default)
CC := gcc
endif
PKGS := hdf5 yaml-0.1

# Every core by default: a plain `make` runs one job per core (make -jN or -j1 still decide).
NPROC := $(shell nproc 2>/dev/null || echo 1)
# (A make started by make shares its parent's job slots.)
ifeq ($(MAKELEVEL)$(filter -j%,$(MAKEFLAGS)),0)
MAKEFLAGS += -j$(NPROC)
endif
MAKEFLAGS += --no-print-directory

# `make run`, `make test` and `make setup` first install missing system packages
# (tools/setup.sh), then run make again: pkg-config's flags are read when a makefile is parsed,
# so only a make started after the install sees them (tests/test_build.sh checks this).
SETUP ?= sh tools/setup.sh
VENV := build/venv
VERSION := $(shell git describe --always --dirty 2>/dev/null || echo unknown)

# Determinism: no FMA contraction, so every build rounds alike (tests/test_determinism.c).
# -fno-math-errno (sqrt sets no errno; nothing here reads it) and -fno-trapping-math (no
# floating-point traps are enabled, so an operation whose result a select discards may be
# carried out) let the loops' kernel evaluations vectorise: the same IEEE operations on the
# same operands, so the same values; neither option allows reassociation or reciprocals.
CFLAGS_BASE := -std=c11 -D_POSIX_C_SOURCE=200809L -fopenmp -ffp-contract=off -fno-math-errno \
	-fno-trapping-math \
	-Wall -Wextra -Werror -Wshadow -Wpointer-arith -Wstrict-prototypes -Wmissing-prototypes \
	-Wwrite-strings -Wformat=2 -Wundef -Wcast-align -Wvla -Wimplicit-fallthrough \
	-Iinclude -DSPH_VERSION='"$(VERSION)"'

# ARCH=native (or any -march value) builds for that instruction set: the candidate tests and
# the four-lane pair terms of the neighbour loops take wider registers (AVX2/AVX-512): 1.3 x
# the portable build's traversal speed on the make bench-peer scene here (docs/physics.md).
# The default is the compiler's portable baseline, safe where the build machine's CPU differs
# from the compute nodes'. Results are the same bit for bit either way: no FMA contraction
# (-ffp-contract=off), no reassociation, so vector code rounds as scalar code does.
ARCH ?=
ARCH_FLAGS := $(if $(ARCH),-march=$(ARCH))
CFLAGS_BASE += $(ARCH_FLAGS) -DSPH_ARCH='"$(if $(ARCH),$(ARCH),portable)"'

ifeq ($(SANITIZE),1)
BUILD := build/sanitize
# -fno-var-tracking: the sanitizers' reports keep their file:line; the loop layer's large
# bodies (src/loops_body.h) compile faster without variable-location tracking (2/3 of the
# time when they were 392, at commit 1390197).
OPT := -O1 -g -fno-var-tracking -fno-omit-frame-pointer -fsanitize=address,undefined \
	-fno-sanitize-recover=all -DSPH_DEBUG
LDSAN := -fsanitize=address,undefined
# The loop layer's bodies (src/loops_<d>d_k<k>.c) without use-after-scope checks: their
# 20 kB block arrays, one per inlined gather, made it 34 s of compile time per file (20 s
# without); no pointer to them leaves the gather. Out-of-bounds checks stay on.
LOOPS_SANFLAGS := -fno-sanitize-address-use-after-scope
else
BUILD := build/release$(if $(ARCH),-$(ARCH))
OPT := -O2 -g
LDSAN :=
endif

PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS = $(shell pkg-config --libs $(PKGS) 2>/dev/null)
CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS = $(shell pkg-config --libs cmocka 2>/dev/null)
# A build on a machine without the libraries stops at once, saying what to do.
PKG_OK = $(shell pkg-config --exists $(PKGS) 2>/dev/null && echo 1)

CFLAGS := $(CFLAGS_BASE) $(OPT) $(PKG_CFLAGS) $(EXTRA_CFLAGS)
LDLIBS = $(PKG_LIBS) -lm
LDFLAGS := -fopenmp $(LDSAN)

SRC := $(wildcard src/*.c)
LIB_OBJ := $(patsubst src/%.c,$(BUILD)/%.o,$(filter-out src/main.c,$(SRC)))
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
BIN := $(if $(filter 1,$(SANITIZE)),$(BUILD)/sph-run,bin/sph-run)

.PHONY: bench bench-io all setup pkg-check run test test-build test-fuzz fuzz fuzz-run test-fresh test-slurm test-c test-shell test-python test-arch venv docs docs-check format format-check clean \
	validate tradeoff check-scenes

all: $(BIN)

# Install missing system packages (apt-get as root), or say exactly what to install.
setup:
	@$(SETUP)

# V=1 shows the full compiler command lines.
Q := $(if $(filter 1,$(V)),,@)
SPH_JOBS = $(or $(patsubst -j%,%,$(filter -j%,$(MAKEFLAGS))),1) jobs

# The compiler and its flags as last used for $(BUILD) (the version string left out): objects
# are compiled again when they change, not only when a source does.
FLAGS_SEEN := $(strip $(CC) $(filter-out -DSPH_VERSION=%,$(CFLAGS)) $(LDFLAGS))
FLAGS_STAMP := $(BUILD)/flags
ifneq ($(FLAGS_SEEN),$(strip $(file <$(FLAGS_STAMP))))
$(shell mkdir -p $(BUILD))
$(file >$(FLAGS_STAMP),$(FLAGS_SEEN))
endif

# Each object depends on the headers it includes (-MMD: $(BUILD)/*.d), so that a change to
# one header recompiles only what reads it. Objects compile silently (V=1 shows the commands);
# the link says what was built.
$(BUILD)/%.o: src/%.c $(FLAGS_STAMP) | $(BUILD) pkg-check
	$(Q)$(CC) $(CFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/loops_%.o: CFLAGS += $(LOOPS_SANFLAGS)

-include $(wildcard $(BUILD)/*.d)

# bin/sph-run is linked again whenever it would come from another build folder (ARCH changed).
BIN_FROM := build/bin-from
$(shell mkdir -p build; [ "`cat $(BIN_FROM) 2>/dev/null`" = "$(BUILD)" ] || echo "$(BUILD)" > $(BIN_FROM))

$(BIN): $(LIB_OBJ) $(BUILD)/main.o $(if $(filter 1,$(SANITIZE)),,$(BIN_FROM))
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@ ($(BUILD): $(words $(filter %.o,$^)) objects, $(SPH_JOBS))")
	$(Q)$(CC) $(LDFLAGS) -o $@ $(filter %.o,$^) $(LDLIBS)

ifneq ($(SANITIZE),1)
$(BUILD)/sph-run: $(LIB_OBJ) $(BUILD)/main.o
	@$(if $(Q),echo "  LD      $@ ($(words $^) objects, $(SPH_JOBS))")
	$(Q)$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)
endif

$(BUILD)/tests/%: tests/%.c $(LIB_OBJ) $(FLAGS_STAMP) | $(BUILD)/tests
	$(Q)$(CC) $(CFLAGS) $(CMOCKA_CFLAGS) -Itests -MMD -MP $(LDFLAGS) -o $@ $< $(LIB_OBJ) \
		$(LDLIBS) $(CMOCKA_LIBS)

-include $(wildcard $(BUILD)/tests/*.d)

$(BUILD) $(BUILD)/tests:
	@mkdir -p $@

pkg-check:
	@$(if $(PKG_OK),:,echo "sph-run: pkg-config finds no $(PKGS): run 'make setup' first \
		(make run and make test run it)" >&2; exit 1)

ifneq ($(SPH_SETUP_DONE),1)
# The outer make: setup, then the same goals in a make that parses the Makefile again.
run test:
	@$(SETUP) && $(MAKE) SPH_SETUP_DONE=1 $@
else
run: $(BIN)
	@$(BIN) --overwrite configs/dam_break_2d.yaml
	@echo "Output: out/dam_break_2d/ (snapshots *.h5, snapshots.xmf for ParaView, diagnostics.csv)"
	@echo "Open out/dam_break_2d/snapshots.xmf in ParaView, or read the .h5 files with h5py."

# What the suites need is built first (in parallel); the suites then run one after another.
test: $(TEST_BIN) $(FUZZ_REPLAY_BIN) $(BIN) $(VENV)/stamp
	@$(if $(Q),echo "  TESTS   $(words $(TEST_BIN)) cmocka programs built")
	@$(MAKE) test-c
	@$(MAKE) test-fuzz
	@$(MAKE) test-shell
	@$(MAKE) test-python
	@$(MAKE) test-arch
	@$(MAKE) test-build
	@$(MAKE) test-install
endif

test-c: $(TEST_BIN) $(BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; SPH_RUN=$(BIN) $$t; done

# The fuzz harnesses (tests/fuzz/) built with $(CC) and fuzz_replay.c's main() instead of
# libFuzzer: every seed and every regression input (a crash make fuzz found, kept) is run
# through the same harness code in every make test, with no clang needed.
FUZZ_HARNESSES := config checkpoint mesh
FUZZ_REPLAY_BIN := $(patsubst %,$(BUILD)/tests/fuzz_%,$(FUZZ_HARNESSES))
FUZZ_HDRS := tests/fuzz/fuzz.h src/output_internal.h
# the config harness's seeds beyond its own: every shipped and test config
FUZZ_SEEDS_config := configs configs/validation tests/data

$(BUILD)/tests/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_replay.c $(FUZZ_HDRS) $(LIB_OBJ) \
		$(FLAGS_STAMP) | $(BUILD)/tests
	$(Q)$(CC) $(CFLAGS) -Isrc -Itests/fuzz $(LDFLAGS) -o $@ $< tests/fuzz/fuzz_replay.c \
		$(LIB_OBJ) $(LDLIBS)

# (Under SANITIZE=1 the same sanitizer options as make fuzz: see fuzz-run.)
test-fuzz: $(FUZZ_REPLAY_BIN)
	@set -e; for h in $(FUZZ_HARNESSES); do echo "== fuzz replay: $$h"; \
		ASAN_OPTIONS=allocator_may_return_null=1 \
		LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp \
		$(BUILD)/tests/fuzz_$$h tests/fuzz/seeds/$$h tests/fuzz/regressions/$$h \
		$$([ $$h = config ] && echo $(FUZZ_SEEDS_config)); done

# make fuzz: each harness under libFuzzer for FUZZ_SECONDS (wall clock), with AddressSanitizer
# and UBSan, built with clang into build/fuzz (its own objects). The corpus that libFuzzer
# grows is kept in build/fuzz/corpus/HARNESS (seeded from tests/fuzz/seeds/HARNESS, the
# regressions, and for the config harness configs/ and tests/data/); a crash, leak or
# timeout is written to build/fuzz/crashes/HARNESS/ and stops that harness (make fails).
# FUZZ_ARGS adds libFuzzer options (e.g. -jobs=2). .ci/run runs make fuzz FUZZ_SECONDS=15.
FUZZ_SECONDS ?= 60
FUZZ_ARGS ?=
FUZZ_CC ?= clang-14
FUZZ_BUILD := build/fuzz
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all
# clang's -Wformat=2 includes -Wformat-nonliteral, which log.c's vfprintf wrapper trips;
# -Wpass-failed: clang cannot vectorise the loops' `omp simd` bodies under ASan (no bug);
# -Wcast-align: clang warns on char * to void ** casts even where alignment is not enforced
# (particles.c's field table casts offsets of its own struct, which are aligned).
FUZZ_CFLAGS := $(filter-out -O% -g,$(CFLAGS_BASE)) -Wno-format-nonliteral -Wno-pass-failed \
	-Wno-cast-align -O1 -g \
	-fno-omit-frame-pointer $(FUZZ_SAN) -fsanitize=fuzzer-no-link $(PKG_CFLAGS)
FUZZ_OBJ := $(patsubst src/%.c,$(FUZZ_BUILD)/%.o,$(filter-out src/main.c,$(SRC)))
FUZZ_BIN := $(patsubst %,$(FUZZ_BUILD)/fuzz_%,$(FUZZ_HARNESSES))

$(FUZZ_BUILD)/%.o: src/%.c | pkg-check
	@mkdir -p $(dir $@)
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -MMD -MP -c $< -o $@

# The loop layer's large bodies at -O0: 2-3 min per file at -O1 under ASan on a loaded
# 2-core machine; the harnesses' scenes are tiny, so their speed does not matter.
$(FUZZ_BUILD)/loops_%.o: FUZZ_CFLAGS += -O0 -fno-sanitize-address-use-after-scope
# (kept: they are prerequisites of pattern rules only, which make would delete afterwards)
.SECONDARY: $(FUZZ_OBJ)

-include $(wildcard $(FUZZ_BUILD)/*.d)

$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_HDRS) $(FUZZ_OBJ)
	@echo "  LD      $@ (clang, libFuzzer, ASan, UBSan)"
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -Isrc -Itests/fuzz -fsanitize=fuzzer -fopenmp -o $@ $< \
		$(FUZZ_OBJ) $(PKG_LIBS) -lm

ifneq ($(SPH_SETUP_DONE),1)
fuzz:
	@$(SETUP) --fuzz && $(MAKE) SPH_SETUP_DONE=1 fuzz
else
fuzz: $(FUZZ_BIN)
	@$(MAKE) fuzz-run
endif

# -close_fd_mask=3: the readers' error messages are the expected outcome of almost every
# input; libFuzzer keeps its own output and the sanitizers' reports.
# allocator_may_return_null: a damaged length in a file's metadata makes HDF5's metadata cache
# ask for a terabyte (H5C_protect); glibc's malloc returns NULL there and HDF5 reports an error,
# and so must ASan's, instead of stopping the run (two such inputs in regressions/).
fuzz-run:
	@set -e; for h in $(FUZZ_HARNESSES); do \
		mkdir -p $(FUZZ_BUILD)/corpus/$$h $(FUZZ_BUILD)/crashes/$$h; \
		echo "== fuzz $$h: $(FUZZ_SECONDS) s (log $(FUZZ_BUILD)/fuzz_$$h.log)"; \
		seeds="tests/fuzz/seeds/$$h tests/fuzz/regressions/$$h"; \
		[ $$h = config ] && seeds="$$seeds $(FUZZ_SEEDS_config)"; \
		ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
		LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp \
		$(FUZZ_BUILD)/fuzz_$$h -max_total_time=$(FUZZ_SECONDS) \
			-timeout=20 -close_fd_mask=3 -print_final_stats=1 \
			-artifact_prefix=$(FUZZ_BUILD)/crashes/$$h/ $(FUZZ_ARGS) \
			$(FUZZ_BUILD)/corpus/$$h $$seeds > $(FUZZ_BUILD)/fuzz_$$h.log 2>&1 || \
			{ tail -n 60 $(FUZZ_BUILD)/fuzz_$$h.log; \
			  echo "fuzz $$h: FAILED; the input is in $(FUZZ_BUILD)/crashes/$$h/"; exit 1; }; \
		grep -E "^#[0-9]+.*(DONE|pulse)|stat::number_of_executed_units|cov:" \
			$(FUZZ_BUILD)/fuzz_$$h.log | tail -n 2; \
	done

test-shell: $(BIN)
	@SPH_RUN=$(BIN) sh tests/test_cli.sh

# The build itself: setup runs before the Makefile that reads pkg-config is parsed.
test-build:
	@sh tests/test_build.sh

# configs/slurm/sph-run.sbatch under a real Slurm: a one-node cluster of its own (munged,
# slurmctld, slurmd as root; tools/setup.sh --slurm installs them), the time-limit warning,
# scancel, a node failure, the limit with no warning (tests/test_slurm.sh, docs/batch.md).
# About 5 minutes; not part of make test (root, daemons); .ci/run runs it.
ifneq ($(SPH_SETUP_DONE),1)
test-slurm:
	@$(SETUP) --slurm && $(MAKE) SPH_SETUP_DONE=1 test-slurm
else
test-slurm: $(BIN)
	@SPH_RUN=$(BIN) bash tests/test_slurm.sh
endif

# The README's two commands on a fresh Debian root (tools/test_fresh.sh: debootstrap minbase,
# chroot, a clean clone of HEAD; needs root, a Debian mirror and PyPI; minutes;
# docs/development.md). Not part of make test; .ci/run runs it. FRESH_ARGS e.g. --keep.
test-fresh:
	bash tools/test_fresh.sh $(FRESH_ARGS)

# Python tools (tools/sph): a virtual environment (VENV, above) rebuilt when requirements.txt
# changes.
$(VENV)/stamp: tools/requirements.txt
	python3 -m venv $(VENV) && $(VENV)/bin/pip install -q -r tools/requirements.txt
	@touch $@

venv: $(VENV)/stamp

test-python: $(VENV)/stamp $(BIN)
	@SPH_RUN=$(BIN) $(VENV)/bin/python -m pytest -q tests/tools

# The build for this machine's instruction set gives the same results bit for bit
# (tests/test_arch.py); its objects go to build/release-native, its binary beside them.
test-arch: $(VENV)/stamp $(BIN)
	@$(MAKE) --no-print-directory ARCH=native SANITIZE= BIN_FROM=build/bin-from-arch \
		build/release-native/sph-run
	@$(VENV)/bin/python tests/test_arch.py $(BIN) build/release-native/sph-run

# Performance: particle-steps/s, pairs/s, time split, memory (docs/performance.md). Not in
# make test: timings are measured, never asserted. BENCH_ARGS=--large adds the 10M box.
bench: bin/sph-run
	python3 tools/bench.py $(BENCH_ARGS)

# Snapshot write rate against the disk's fsync bandwidth, on the 1M and 10M boxes (issue 17,
# docs/performance.md "Snapshot write rate"): a few minutes and 1.5 GB of memory.
bench-io: bin/sph-run
	python3 tools/bench.py --io 1000000,10000000 $(BENCH_ARGS)

# Peer comparison with SPlisHSPlasH (issue 6): installs it into build/venv-peer once.
# PEER_ARGS e.g. --end 0.1 --threads 1,2 --spacing 0.04.
bench-peer: bin/sph-run
	python3 tools/bench_peer.py $(PEER_ARGS)

# Validation and the speed-accuracy sweep: long (minutes), not part of make test. Runs are
# cached in out/runs/ (rerun with ARGS=--rerun).
validate: $(VENV)/stamp bin/sph-run
	$(VENV)/bin/python tools/validate.py $(ARGS)

tradeoff: $(VENV)/stamp bin/sph-run
	$(VENV)/bin/python tools/tradeoff.py $(ARGS)

# Every shipped scene (configs/*.yaml) at full length: no fluid particle inside a wall, outside
# the domain or lost (tools/check_scenes.py; minutes: the 3D dam break alone ~2 min on 2 threads).
# make test runs a short variant (tests/tools/test_check_scenes.py).
check-scenes: $(VENV)/stamp $(BIN)
	SPH_RUN=$(BIN) $(VENV)/bin/python tools/check_scenes.py $(ARGS)

docs: bin/sph-run
	bin/sph-run --config-reference > docs/config.md

format:
	clang-format -i src/*.c src/*.h include/*.h tests/*.c tests/*.h

format-check:
	clang-format --dry-run -Werror src/*.c src/*.h include/*.h tests/*.c tests/*.h

clean:
	rm -rf build bin

# Install, e.g. as an environment-modules/Lmod tree (docs/install.md):
#   make install PREFIX=/opt/apps/sph-run/1.0 [DESTDIR=/staging]
#   make uninstall PREFIX=/opt/apps/sph-run/1.0
# bin/sph-run and bin/sph, share/man/man1/sph-run.1 (made from `sph-run --help` by
# tools/man.py), share/sph-run/{tools,configs}, share/doc/sph-run. tools/install.sh holds the
# file list and keeps share/sph-run/install-manifest.txt, from which uninstall removes exactly
# what was installed (also what a later version no longer ships), and never anything else.
PREFIX ?= /usr/local
DESTDIR ?=
MAN_PAGE := $(BUILD)/sph-run.1
# The page's date: the last commit's, so that a rebuild of the same commit makes the same page.
MAN_DATE = $(shell git log -1 --format=%cs 2>/dev/null)

.PHONY: man install uninstall test-install

$(MAN_PAGE): $(BIN) tools/man.py
	$(Q)python3 tools/man.py --date '$(MAN_DATE)' $(BIN) > $@.tmp && mv $@.tmp $@

man: $(MAN_PAGE)

install: $(BIN) $(MAN_PAGE)
	@sh tools/install.sh install --destdir '$(DESTDIR)' --prefix '$(PREFIX)' --bin '$(BIN)' \
		--man '$(MAN_PAGE)' --version '$(VERSION)'

uninstall:
	@sh tools/install.sh uninstall --destdir '$(DESTDIR)' --prefix '$(PREFIX)'

# Install into a temporary DESTDIR and PREFIX, run what was installed, uninstall.
test-install: $(BIN) $(MAN_PAGE)
	@SPH_MAKE='$(MAKE)' sh tests/test_install.sh
