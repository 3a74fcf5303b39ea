# The two set-up commands: `make demo` and `make test`. Both install missing Debian packages.
BUILD      ?= build
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
VALGRIND_BUILD ?= build-valgrind
JOBS       ?= $(shell nproc)
WERROR     ?= $(if $(CI),ON,OFF)

.PHONY: all deps web validator build demo test lint test-fast test-asan test-tsan test-valgrind clean format tidy

all: build

deps:
	@scripts/install-deps.sh build

# The viewer page's JavaScript (veggie view), from npm with the lockfile; the build copies what the
# page uses into $(BUILD)/web.
web: web/node_modules/.package-lock.json
web/node_modules/.package-lock.json: web/package-lock.json web/package.json
	cd web && npm ci --no-audit --no-fund --loglevel=error

# The Khronos glTF validator, from npm with its lockfile: test_export and test_color run it on
# our GLBs (they skip it when it is missing).
validator: tools/gltf-validator/node_modules/.package-lock.json
tools/gltf-validator/node_modules/.package-lock.json: tools/gltf-validator/package-lock.json tools/gltf-validator/package.json
	cd tools/gltf-validator && npm ci --no-audit --no-fund --loglevel=error

build: deps web
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DVW_WERROR=$(WERROR) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	./$(BUILD)/veggie demo -o demo-run

# Release build: every test, both tiers; then the sanitizer build: every test not labelled slow.
test: build lint validator
	@scripts/install-deps.sh test
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	@$(MAKE) --no-print-directory test-asan

test-asan:
	@cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVW_SANITIZE=ON -DVW_WERROR=$(WERROR) >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -LE slow

# ThreadSanitizer on the tests that run threads: the pool, the rasterizer, the loss, Adam, the
# regularizer, the trainer, the renderer (Embree), image loading. No suppressions: Embree and TBB
# are not instrumented and synchronise through atomics TSan cannot see, so reports from inside
# them are false (e.g. a string compare on a TBB worker of a block Embree's rtcNewDevice wrote);
# ignore_noninstrumented_modules drops those and keeps every access our own code makes.
TSAN_TESTS ?= test_core|test_raster|test_raster_grad|test_loss|test_adam|test_regularizer|test_train|test_train_nan|test_render|test_image
test-tsan:
	@cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVW_TSAN=ON -DVW_WERROR=$(WERROR) >/dev/null
	@cmake --build $(TSAN_BUILD) -j $(JOBS)
	TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ignore_noninstrumented_modules=1" \
	  ctest --test-dir $(TSAN_BUILD) --output-on-failure -j $(JOBS) -R '^($(TSAN_TESTS))$$'

# Valgrind memcheck on every test not labelled slow (each test binary runs under valgrind through
# CMake's test launcher, CMAKE_CROSSCOMPILING_EMULATOR, which CMake 3.25 applies to every test;
# the CLI tests' veggie runs are traced too): any error or a definite or
# indirect leak fails the test. Suppressions: tools/valgrind.supp. Not in `make test`: it is slow.
VALGRIND = valgrind;--error-exitcode=1;--leak-check=full;--errors-for-leak-kinds=definite,indirect;--show-leak-kinds=definite,indirect;--trace-children=yes;--trace-children-skip=/bin/*,/usr/bin/*;--suppressions=$(CURDIR)/tools/valgrind.supp;--quiet
test-valgrind:
	@cmake -S . -B $(VALGRIND_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVW_WERROR=$(WERROR) \
	  "-DCMAKE_CROSSCOMPILING_EMULATOR=$(VALGRIND)" -DVW_TEST_TIMEOUT_SCALE=20 >/dev/null
	@cmake --build $(VALGRIND_BUILD) -j $(JOBS)
	ctest --test-dir $(VALGRIND_BUILD) --output-on-failure -j $(JOBS) -LE slow

# The layer stack, clang-format's style (.clang-format) and the function-length limits.
lint:
	@tools/check_layers.sh src
	@git ls-files '*.c' '*.h' | xargs clang-format --dry-run -Werror
	@echo "format: clang-format clean"
	@tools/check_function_length.sh

format:
	git ls-files '*.c' '*.h' | xargs clang-format -i

tidy: build
	clang-tidy -p $(BUILD) src/*/*.c

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(TSAN_BUILD) $(VALGRIND_BUILD)
