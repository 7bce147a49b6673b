# The two entry points a newcomer needs: `make demo` and `make test` (both install what is missing first).
BUILD ?= build
JOBS ?= 2

.PHONY: deps configure build demo test bench clean

deps:
	scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	$(BUILD)/apps/sppnet devices
	$(BUILD)/apps/sppnet demo -o $(BUILD)/demo

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

bench: build
	$(BUILD)/apps/sppnet bench gemm

clean:
	rm -rf $(BUILD)
