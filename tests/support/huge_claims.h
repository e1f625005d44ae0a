#pragma once

// Files whose headers claim sizes of many gigabytes, for the tests that such a
// header is refused before anything is allocated. Each is made from
// a small valid file, so that everything but the claim is right (magic,
// version, checksum).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "platform/error.h"

namespace th::test {

// `arrayFile` (the bytes of a valid array file, platform/array_file.h) with its
// first array claiming `elements` elements (a multiple of 65536, as two
// dimensions) and the matching
// byte count, the checksum made right again.
std::string withHugeArrayClaim(const std::string &arrayFile,
                               uint64_t elements = uint64_t{ 1 } << 34);

// A 16-bit mono WAV file of `samples` real samples whose data chunk claims
// `claimedBytes` bytes (and its RIFF size to match, as far as 32 bits go).
std::string wavClaiming(uint32_t claimedBytes, int samples = 800);

// One GiB: the address space a child may add in these tests, far below what a
// believed claim would take.
inline constexpr uint64_t kClaimTestAddressSpace = uint64_t{ 1 } << 30;

// Writes the array file `valid` again beside it with withHugeArrayClaim, and
// checks (reporting to GoogleTest) that `load` refuses that copy in a child
// under the memory limit, with an error that names it and says its array does
// not fit.
void expectArrayClaimRefused(const std::filesystem::path &valid,
                             const std::function<Status(const std::filesystem::path &)> &load);

} // namespace th::test
