# The front door. Every target first installs what is missing from Debian's
# packages (scripts/install-deps: quiet when all is there).
SCENARIO ?= scenarios/vr3x.json
OUT      ?= out/$(basename $(notdir $(SCENARIO)))
SIMFLAGS ?=

.PHONY: all deps host sim swarm test test-asan flight qemu qemu-test bench fuzz clean

all: host

deps:
	@./scripts/install-deps

host: deps
	@cmake --preset host >/dev/null
	@cmake --build --preset host

# Fly a simulated V-R3x swarm (three satellites, one day) and print its report.
sim: host
	./build/host/bin/swarmsat-sim $(SCENARIO) --out $(OUT) $(SIMFLAGS)

# Issue 7's two-day V-R3x swarm with the S-band radio (crosslinks, ranging,
# state sharing, the bulk link test) and its report and plots.
swarm: host
	./build/host/bin/swarmsat-sim scenarios/vr3x-swarm.json --out out/vr3x-swarm $(SIMFLAGS)

# Build all three targets and run every test: unit, simulation, QEMU boot.
test: host flight
	ctest --preset host

# The host tests again under AddressSanitizer and UBSan.
test-asan: deps
	@cmake -S . -B build/asan -DSWARMSAT_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
	@cmake --build build/asan -j2
	ctest --test-dir build/asan --output-on-failure -j2 -LE qemu

# The flight image: swarmsat-samd51.elf/.bin, map and size report vs budget.
flight: deps
	@cmake --preset samd51 -DSWARMSAT_ALLOW_TEST_KEY=ON >/dev/null
	@cmake --build --preset samd51

# The Cortex-M4F image for QEMU mps2-an386, and its boot tests alone.
qemu: deps
	@cmake --preset qemu-an386 >/dev/null
	@cmake --build --preset qemu-an386

qemu-test: host
	ctest --preset host -L qemu

bench: host
	./bench/run-benchmarks

# Every parser under libFuzzer (ASan + UBSan), FUZZ_SECONDS each.
FUZZ_SECONDS ?= 60
fuzz: deps
	@./scripts/run-fuzz $(FUZZ_SECONDS)

clean:
	rm -rf build out
