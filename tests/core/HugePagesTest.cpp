// adviseHugePages is a hint: it never changes an array's contents, and where the kernel offers
// transparent huge pages on request the advised range is backed by them once touched (what the
// tree build's fewer page faults rest on).

#include "tessera/core/HugePages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

using namespace tessera;

namespace {

struct FreeDeleter {
    void operator()(void* data) const { std::free(data); }
};

std::unique_ptr<unsigned char[], FreeDeleter> hugeAligned(std::size_t bytes) {
    return std::unique_ptr<unsigned char[], FreeDeleter>(static_cast<unsigned char*>(std::aligned_alloc(hugePageBytes, bytes)));
}

// The AnonHugePages figure (kB) of the mapping that holds `address`, from /proc/self/smaps; -1 if
// it cannot be read.
long anonHugePagesKb(const void* address) {
    std::ifstream smaps("/proc/self/smaps");
    const auto at = reinterpret_cast<std::uintptr_t>(address);
    std::string line;
    bool inside = false;
    while (std::getline(smaps, line)) {
        std::uintptr_t from = 0;
        std::uintptr_t to = 0;
        char dash = 0;
        std::istringstream range(line);
        if (range >> std::hex >> from >> dash >> to && dash == '-') {
            inside = from <= at && at < to;
        } else if (inside && line.rfind("AnonHugePages:", 0) == 0) {
            return std::stol(line.substr(std::strlen("AnonHugePages:")));
        }
    }
    return -1;
}

// The kernel's transparent huge page modes, the chosen one in brackets ("always [madvise] never").
std::string transparentHugePageModes() {
    std::ifstream enabled("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string modes;
    std::getline(enabled, modes);
    return modes;
}

}  // namespace

TEST(HugePages, AdviceKeepsContents) {
    const std::size_t bytes = 3 * hugePageBytes;
    const auto data = hugeAligned(bytes);
    ASSERT_NE(data, nullptr);
    for (std::size_t i = 0; i < bytes; ++i) {
        data[i] = static_cast<unsigned char>(i * 131 + 7);
    }
    // Also a range that starts and ends inside huge pages (only its whole huge page is advised).
    adviseHugePages(data.get() + 4096, bytes - 8192);
    adviseHugePages(data.get(), bytes);
    for (std::size_t i = 0; i < bytes; ++i) {
        ASSERT_EQ(data[i], static_cast<unsigned char>(i * 131 + 7)) << "byte " << i;
    }
}

TEST(HugePages, AdvisedRangeIsBackedByHugePagesWhereOffered) {
    const std::string modes = transparentHugePageModes();
    if (modes.find("[madvise]") == std::string::npos && modes.find("[always]") == std::string::npos) {
        GTEST_SKIP() << "transparent huge pages not offered on request here: '" << modes << "'";
    }
    const std::size_t bytes = 4 * hugePageBytes;
    const auto data = hugeAligned(bytes);
    ASSERT_NE(data, nullptr);
    adviseHugePages(data.get(), bytes);
    for (std::size_t i = 0; i < bytes; i += 4096) {
        data[i] = 1;  // the first touches, which a huge page serves 512 at a time
    }
    const long kb = anonHugePagesKb(data.get());
    ASSERT_GE(kb, 0) << "no mapping of the array in /proc/self/smaps";
    EXPECT_GE(kb, static_cast<long>(hugePageBytes / 1024)) << "not one of the four advised huge pages was huge";
}

TEST(HugePages, BufferStartsOnAHugePageFromOneHugePageUpAndHoldsItsBytes) {
    for (const std::size_t bytes : {std::size_t{1000}, hugePageBytes - 1, hugePageBytes, 5 * hugePageBytes + 12345}) {
        auto* data = static_cast<unsigned char*>(allocateHugePageBuffer(bytes));
        ASSERT_NE(data, nullptr);
        if (bytes >= hugePageBytes) {
            EXPECT_EQ(reinterpret_cast<std::uintptr_t>(data) % hugePageBytes, 0u) << bytes << " bytes";
        }
        for (std::size_t i = 0; i < bytes; ++i) {
            data[i] = static_cast<unsigned char>(i * 131 + 7);
        }
        for (std::size_t i = 0; i < bytes; ++i) {
            ASSERT_EQ(data[i], static_cast<unsigned char>(i * 131 + 7)) << "byte " << i << " of " << bytes;
        }
        releaseHugePageBuffer(data, bytes);
    }
}

TEST(HugePages, BufferIsBackedByHugePagesWhereOffered) {
    const std::string modes = transparentHugePageModes();
    if (modes.find("[madvise]") == std::string::npos && modes.find("[always]") == std::string::npos) {
        GTEST_SKIP() << "transparent huge pages not offered on request here: '" << modes << "'";
    }
    const std::size_t bytes = 3 * hugePageBytes + 4096;  // the last huge page only begun
    auto* data = static_cast<unsigned char*>(allocateHugePageBuffer(bytes));
    ASSERT_NE(data, nullptr);
    for (std::size_t i = 0; i < bytes; i += 4096) {
        data[i] = 1;
    }
    const long kb = anonHugePagesKb(data);
    releaseHugePageBuffer(data, bytes);
    ASSERT_GE(kb, 0) << "no mapping of the buffer in /proc/self/smaps";
    EXPECT_GE(kb, static_cast<long>(hugePageBytes / 1024)) << "not one of the buffer's four huge pages was huge";
}
