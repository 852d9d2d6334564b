// Figures and files are written atomically (issue 15, item 5): a figure that gnuplot could not write
// completely (a full disk) is refused and the old one kept; -o and --plot through a symbolic link
// write its target and keep the link; what is not a regular file (a FIFO here: a device node needs
// rights a test may not have) is refused; an interrupted run (Ctrl-C)
// leaves no temporary file.
#include <csignal>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "scanbound/plot.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::read_file;
using scanbound::test::write_text;

extern char** environ;

namespace {


// A gnuplot wrapper (SCANBOUND_GNUPLOT) that runs the real gnuplot after `prelude`.
fs::path gnuplot_wrapper(const fs::path& dir, const std::string& prelude) {
  const auto p = dir / "gnuplot-wrapper.sh";
  write_text(p, "#!/bin/sh\n" + prelude + "\nexec '" + scanbound::plot::find_gnuplot() + "' \"$@\"\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

struct EnvGuard {
  explicit EnvGuard(const fs::path& gnuplot) { ::setenv("SCANBOUND_GNUPLOT", gnuplot.c_str(), 1); }
  ~EnvGuard() { ::unsetenv("SCANBOUND_GNUPLOT"); }
};

std::vector<std::string> leftovers(const fs::path& dir, const std::vector<std::string>& expected) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (std::find(expected.begin(), expected.end(), n) == expected.end()) out.push_back(n);
  }
  return out;
}

}  // namespace

TEST(CliAtomic, FigureThatGnuplotCouldNotFinishIsRefusedAndTheOldOneKept) {
  const auto dir = scanbound::test::temp_dir("cli-atomic-full");
  // gnuplot alone on a "full disk": its files may not exceed 2 KiB (ulimit -f counts 512-byte blocks
  // in sh), and SIGXFSZ is ignored, so its writes fail silently and it exits 0.
  const auto wrapper = gnuplot_wrapper(dir, "trap '' XFSZ\nulimit -f 4");
  EnvGuard env(wrapper);
  for (const std::string ext : {"svg", "png", "pdf"}) {
    SCOPED_TRACE(ext);
    const auto fig = dir / ("fig." + ext);
    write_text(fig, "old figure");
    const auto r = run_cli("probe --plot " + quote(fig));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("could not be written completely"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(fig.string()), std::string::npos) << r.err;
    EXPECT_EQ(read_file(fig), "old figure");
  }
  EXPECT_EQ(leftovers(dir, {"fig.svg", "fig.png", "fig.pdf", "gnuplot-wrapper.sh"}), std::vector<std::string>{});
  fs::remove_all(dir);
}

TEST(CliAtomic, OutputThroughASymlinkWritesItsTarget) {
  const auto dir = scanbound::test::temp_dir("cli-atomic-link");
  fs::create_directory(dir / "real");
  fs::create_symlink("real/probe.toml", dir / "link.toml");  // relative, dangling until written
  fs::create_symlink(dir / "real" / "fig.svg", dir / "link.svg");
  const auto r = run_cli("probe -o " + quote(dir / "link.toml") + " --plot " + quote(dir / "link.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.toml"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.svg"));
  EXPECT_NE(read_file(dir / "real" / "probe.toml").find("[physical]"), std::string::npos);
  EXPECT_NE(read_file(dir / "real" / "fig.svg").find("</svg>"), std::string::npos);
  EXPECT_EQ(leftovers(dir / "real", {"probe.toml", "fig.svg"}), std::vector<std::string>{});
  fs::remove_all(dir);
}

TEST(CliAtomic, DevicesAndFifosAreRefused) {
  const auto dir = scanbound::test::temp_dir("cli-atomic-device");
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir / "fifo.svg").c_str(), 0600), 0);
  for (const auto& args : {"simulate -o " + quote(dir / "fifo.csv"),
                           "probe --plot " + quote(dir / "fifo.svg")}) {
    SCOPED_TRACE(args);
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
  }
  const auto r = run_cli("simulate -o " + quote(dir / "fifo.csv"));
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  const auto p = run_cli("probe --plot " + quote(dir / "fifo.svg"));
  EXPECT_NE(p.err.find("not a regular file"), std::string::npos) << p.err;
  fs::remove_all(dir);
}

TEST(CliAtomic, InterruptedFigureLeavesNoTemporaryFile) {
  const auto dir = scanbound::test::temp_dir("cli-atomic-interrupt");
  // A gnuplot that creates its output and then hangs (as on a slow disk) until it is interrupted.
  const auto wrapper = dir / "hanging-gnuplot.sh";
  write_text(wrapper,
             "#!/bin/sh\nout=$(printf '%s' \"$2\" | sed \"s/.*outfile = '\\(.*\\)'$/\\1/\")\n"
             ": > \"$out\"\necho started > " + quote(dir / "started") + "\nsleep 5\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  EnvGuard env(wrapper);
  const auto fig = dir / "fig.svg";
  const std::string cli = SCANBOUND_CLI, plot = fig.string();
  std::vector<char*> argv = {const_cast<char*>(cli.c_str()), const_cast<char*>("probe"), const_cast<char*>("--plot"),
                             const_cast<char*>(plot.c_str()), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, cli.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  for (int i = 0; i < 200 && !fs::exists(dir / "started"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_TRUE(fs::exists(dir / "started")) << "gnuplot was not started";
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << "ended by SIGINT";
  EXPECT_EQ(leftovers(dir, {"hanging-gnuplot.sh", "started"}), std::vector<std::string>{});
  // Nor the private work folder in the temporary directory.
  const std::string prefix = "scanbound-plot-" + std::to_string(pid) + "-";
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_NE(e.path().filename().string().rfind(prefix, 0), 0u) << "left behind: " << e.path();
  fs::remove_all(dir);
}
