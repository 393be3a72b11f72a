# Thin wrapper: every target first installs missing Debian packages, then configures and builds with CMake.
# The real build lives in CMakeLists.txt / CMakePresets.json.
JOBS ?= 2
LATENCY_STEPS ?= 20000
PRESET ?= release
BUILD_DIR = build/$(PRESET)

.PHONY: all deps configure build test test-asan demo bench format clean

all: build

deps:
	@./scripts/install-deps

configure: deps
	@cmake --preset $(PRESET) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j$(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS) $(CTEST_ARGS)

# libfastrtps 2.9 itself trips new-delete-type-mismatch (its statistics writer, inside the library, not
# our code): that one check is off; leaks inside libcrypto (Fast DDS's security plugin) are suppressed by
# tests/lsan.supp; everything else ASan, LSan and UBSan find fails the run.
test-asan:
	@ASAN_OPTIONS=new_delete_type_mismatch=0:$(ASAN_OPTIONS) UBSAN_OPTIONS=print_stacktrace=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  $(MAKE) --no-print-directory test PRESET=asan

demo: build
	@$(BUILD_DIR)/bin/snnpilot demo $(DEMO_ARGS)

bench: build
	@$(BUILD_DIR)/bench/snnpilot_bench $(BENCH_ARGS)
	@for t in intra shm udp; do for m in raw component; do \
	  $(BUILD_DIR)/bench/snnpilot_latency --mode $$m --transport $$t --rate 500 --steps $(LATENCY_STEPS); done; done

format:
	@git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | xargs clang-format -i

clean:
	rm -rf build
