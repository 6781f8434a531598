// tests/fuzz/fuzz_target.h: what every fuzz target of the parsers a user feeds files to defines.
//
// Each target is one function, DEMOGEN_FUZZ_TARGET(data, size), built twice: linked with
// libFuzzer (`cmake --preset fuzz`, clang) as a coverage-guided fuzzer, and linked with
// replay_main.cc as a ctest test that runs the target on every file of its corpus folder
// (tests/fuzz/corpus/<target>/), so the seeds and every crash reproducer found run in each
// build, the sanitizer presets included. A target must return normally on any input: an
// error is a Status, never a crash, an abort, a leak or a hang.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

#define DEMOGEN_FUZZ_TARGET(data, size) extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
