# The two set-up commands of README.md. Both install what is missing first.
JOBS ?= $(shell nproc)
PRESET ?= release
GRANARY := build/$(PRESET)/tools/granary/granary

.PHONY: deps build demo test asan-test clean

deps:
	bash tools/install-deps.sh

build: deps
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET) -j $(JOBS)

demo: build
	$(GRANARY) demo build/demo

test: build
	ctest --preset $(PRESET) -j $(JOBS)

asan-test: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

clean:
	rm -rf build
