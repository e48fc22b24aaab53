// The choice of the ray kernel (core/Isa.hpp): what this CPU runs, and TESSERA_ISA, which forces
// one for measurements (docs/performance.md, "AVX-512").

#include "tessera/core/Error.hpp"
#include "tessera/core/Isa.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

using namespace tessera;

namespace {

// Sets TESSERA_ISA for one scope and restores what it was.
class ForcedIsa {
public:
    explicit ForcedIsa(const char* value) {
        const char* const before = std::getenv("TESSERA_ISA");
        had_ = before != nullptr;
        before_ = had_ ? before : "";
        setenv("TESSERA_ISA", value, 1);
    }
    ~ForcedIsa() {
        if (had_) {
            setenv("TESSERA_ISA", before_.c_str(), 1);
        } else {
            unsetenv("TESSERA_ISA");
        }
    }
    ForcedIsa(const ForcedIsa&) = delete;
    ForcedIsa& operator=(const ForcedIsa&) = delete;

private:
    bool had_ = false;
    std::string before_;
};

bool lists(const std::vector<Isa>& isas, Isa isa) {
    return std::find(isas.begin(), isas.end(), isa) != isas.end();
}

}  // namespace

TEST(Isa, EveryCpuRunsSse2AndAvx512ComesOnlyWithAvx2) {
    const std::vector<Isa> isas = supportedIsas();
    ASSERT_FALSE(isas.empty());
    EXPECT_EQ(isas.front(), Isa::sse2);
    if (lists(isas, Isa::avx512)) {
        EXPECT_TRUE(lists(isas, Isa::avx2));
    }
    EXPECT_EQ(treeWidth(Isa::sse2), 4);
    EXPECT_EQ(treeWidth(Isa::avx2), 8);
    EXPECT_EQ(treeWidth(Isa::avx512), 8);  // the AVX2 kernel's tree, walked by AVX-512 instructions
}

TEST(Isa, TheChosenKernelIsOneThisCpuRuns) {
    ForcedIsa none("");
    EXPECT_TRUE(lists(supportedIsas(), bestIsa()));
}

TEST(Isa, TesseraIsaForcesEveryKernelThisCpuRuns) {
    for (const Isa isa : supportedIsas()) {
        ForcedIsa forced(isaName(isa));
        EXPECT_EQ(bestIsa(), isa) << isaName(isa);
    }
}

TEST(Isa, TesseraIsaNamingNoKernelIsAUsageErrorThatSaysWhatIsAllowed) {
    ForcedIsa forced("avx1024");
    try {
        bestIsa();
        FAIL() << "TESSERA_ISA=avx1024 was accepted";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage);
        const std::string message = error.what();
        EXPECT_NE(message.find("TESSERA_ISA=avx1024"), std::string::npos) << message;
        EXPECT_NE(message.find("sse2, avx2 or avx512"), std::string::npos) << message;
    }
}

TEST(Isa, TesseraIsaNamingAKernelThisCpuCannotRunIsAUsageError) {
    const std::vector<Isa> isas = supportedIsas();
    if (lists(isas, Isa::avx512)) {
        GTEST_SKIP() << "this CPU runs every kernel, so none can be refused";
    }
    const Isa missing = lists(isas, Isa::avx2) ? Isa::avx512 : Isa::avx2;
    ForcedIsa forced(isaName(missing));
    try {
        bestIsa();
        FAIL() << "a kernel this CPU cannot run was accepted";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage);
        EXPECT_NE(std::string(error.what()).find("cannot run"), std::string::npos) << error.what();
    }
}
