// The command line's contract: exit codes (0 ok, 1 error, 2 usage), help,
// version, device listing, and the messages for misuse.
#include <gtest/gtest.h>

#include "support/cli_run.h"

using vktex::test::runCli;

TEST(CliBasics, NoArgumentsIsAUsageError) {
    const auto r = runCli({});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("usage: vktex COMMAND"), std::string::npos) << r.err;
}

TEST(CliBasics, HelpListsCommandsOnStdout) {
    const auto r = runCli({"--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("info"), std::string::npos);
    EXPECT_NE(r.out.find("devices"), std::string::npos);
    EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(CliBasics, UnknownCommand) {
    const auto r = runCli({"frobnicate"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos) << r.err;
}

TEST(CliBasics, SubcommandHelpNamesItsOptions) {
    const auto r = runCli({"info", "--help"});
    EXPECT_EQ(r.exit_code, 0);
    for (const char* opt : {"--scene", "--mesh", "--images", "--quiet", "--verbose", "--validate", "--device"})
        EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

TEST(CliBasics, UnknownOptionIsAUsageError) {
    const auto r = runCli({"info", "--scnee", "x"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown option '--scnee'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("vktex info --help"), std::string::npos) << r.err;
}

TEST(CliBasics, MissingRequiredOptionIsAUsageError) {
    const auto r = runCli({"info", "--mesh", "m.ply"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("missing required option --scene"), std::string::npos) << r.err;
}

TEST(CliBasics, OptionWithoutValueIsAUsageError) {
    const auto r = runCli({"info", "--scene"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("'--scene' needs a value"), std::string::npos) << r.err;
}

TEST(CliBasics, QuietAndVerboseExcludeEachOther) {
    const auto r = runCli({"devices", "--quiet", "--verbose"});
    EXPECT_EQ(r.exit_code, 2);
}

TEST(CliBasics, InputErrorExitsOneWithTheFileNamed) {
    const auto r = runCli({"info", "--scene", "/nonexistent/scene", "--mesh", "/nonexistent/mesh.ply"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("/nonexistent/"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliBasics, VersionNamesTheDevice) {
    const auto r = runCli({"--version"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("vktex " VKTEX_VERSION), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Vulkan device: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("llvmpipe"), std::string::npos) << "expected lavapipe on this machine: " << r.out;
}

TEST(CliBasics, RunsWithAHugePageHeapUnlessToldOtherwise) {
    // Without the tunable, vktex starts itself again with it set.
    auto r = runCli({"--version"}, {"GLIBC_TUNABLES="});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("heap: transparent huge pages (GLIBC_TUNABLES 'glibc.malloc.hugetlb=1')"), std::string::npos)
        << r.out;
    // Other tunables are kept; an explicit choice is respected.
    r = runCli({"--version"}, {"GLIBC_TUNABLES=glibc.malloc.check=0"});
    EXPECT_NE(r.out.find("'glibc.malloc.check=0:glibc.malloc.hugetlb=1'"), std::string::npos) << r.out;
    r = runCli({"--version"}, {"GLIBC_TUNABLES=glibc.malloc.hugetlb=0"});
    EXPECT_NE(r.out.find("heap: 4 KiB pages (GLIBC_TUNABLES 'glibc.malloc.hugetlb=0')"), std::string::npos) << r.out;
}

TEST(CliBasics, DevicesListsLimitsUnderValidation) {
    const auto r = runCli({"devices", "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("llvmpipe"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("maxStorageBufferRange"), std::string::npos);
    EXPECT_NE(r.out.find("maxComputeSharedMemorySize"), std::string::npos);
    EXPECT_NE(r.out.find("subgroup size"), std::string::npos);
    EXPECT_NE(r.out.find("64-bit buffer atomics       yes"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("* 0:"), std::string::npos) << "the chosen device is marked: " << r.out;
    EXPECT_TRUE(r.err.empty()) << "no validation or other messages expected: " << r.err;
}

TEST(CliBasics, UnknownDeviceSelectorListsDevices) {
    const auto r = runCli({"devices", "--device", "no-such-gpu"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no-such-gpu"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("llvmpipe"), std::string::npos) << "the error lists the devices: " << r.err;
}
