# The front door. `make demo` and `make test` each do the whole set-up first.
BUILD ?= build
JOBS ?= 2
# librosbag's CMake config needs Debian's python3; keep /usr/bin first for configure.
CMAKE_ENV = PATH=/usr/bin:$$PATH
CMAKE_FLAGS ?=

.PHONY: all setup configure build test demo bench clean format

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt:
	$(CMAKE_ENV) cmake -S . -B $(BUILD) -DPython3_EXECUTABLE=/usr/bin/python3 $(CMAKE_FLAGS)

configure: setup $(BUILD)/CMakeCache.txt

build: configure
	$(CMAKE_ENV) cmake --build $(BUILD) -j$(JOBS)
	@bash scripts/vendor_web.sh $(BUILD)

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

demo: build
	@bash scripts/demo.sh $(BUILD)

bench: build
	@bash scripts/bench.sh $(BUILD)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD)
