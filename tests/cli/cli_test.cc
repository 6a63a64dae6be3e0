// The graspflow command as a user runs it: a real process, real graph files, real signals.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace {

namespace fs = std::filesystem;

struct Output {
  int status = -1;
  std::string text;  // stdout and stderr together
};

/// Runs a shell command line, capturing stdout and stderr together.
Output graspflow_shell(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  Output out;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.text.append(buf.data(), n);
  const int raw = pclose(pipe);
  out.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
}

Output graspflow(const std::string& args) { return graspflow_shell(std::string(GRASPFLOW_BIN) + " " + args); }

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("graspflow_cli_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  static nlohmann::json read_json(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
  }
  fs::path dir_;
};

const std::string kGraphs = std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/";

/// Waits until `pid` runs graspflow and has blocked SIGINT (its main() does so first thing), so
/// that a signal sent next reaches its watcher rather than the default action. The executable
/// is checked too: between fork and exec the child is still the test, whose mask says nothing.
void wait_until_signals_are_watched(pid_t pid) {
  const auto graspflow_exe = fs::canonical(GRASPFLOW_BIN);
  for (int i = 0; i < 1000; ++i) {
    std::error_code ec;
    if (fs::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec) != graspflow_exe) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("SigBlk:", 0) == 0 && (std::stoull(line.substr(7), nullptr, 16) & (1ull << (SIGINT - 1))))
        return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ADD_FAILURE() << "graspflow never blocked SIGINT";
}

TEST_F(CliTest, RunWritesStatsJsonWithTheDocumentedKeysAndBalancedCounts) {
  const std::string stats = (dir_ / "stats.json").string();
  Output o = graspflow("run " + kGraphs + "busy_chain.yaml --frames 40 --set work1.ms=0.2 --stats-json " + stats);
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("graph busy_chain: 40 frames completed"), std::string::npos) << o.text;
  auto j = read_json(stats);
  EXPECT_EQ(j["frames_admitted"], 40);
  EXPECT_EQ(j["frames_completed"], 40);
  EXPECT_EQ(j["frames_dropped"], 0);
  EXPECT_EQ(j["frames_failed"], 0);
  EXPECT_LE(j["in_flight_max"].get<int>(), 4);
  EXPECT_GT(j["wall_seconds"].get<double>(), 0);
  EXPECT_EQ(j["stages"]["work3"]["frames"], 40);
  EXPECT_NEAR(j["stages"]["work3"]["latency_ms"]["p50"].get<double>(), 1.0, 0.3);
  EXPECT_NEAR(j["stages"]["work1"]["latency_ms"]["p50"].get<double>(), 0.2, 0.1);
  EXPECT_EQ(j["edges"]["work8.out->check.in"]["drops"], 0);
}

// `check --predict` with two profiles predicts each worker count from the profile run with the
// nearest: the second profile here is the first's run made out to be at two workers, its work1
// ten times dearer, so the two blocks name their own profile and the two-worker prediction (one
// frame in flight) is the slower.
TEST_F(CliTest, CheckPredictsEachWorkerCountFromTheProfileNearestIt) {
  const std::string one = (dir_ / "one.json").string(), two = (dir_ / "two.json").string();
  ASSERT_EQ(graspflow("run " + kGraphs + "busy_chain.yaml --frames 40 --depth 1 --workers 1 --stats-json " + one).status, 0);
  nlohmann::json j = read_json(one);
  j["workers"] = 2;
  j["depth"] = 4;
  for (const char* key : {"busy_seconds", "cpu_seconds"})
    if (j["stages"]["work1"].contains(key)) j["stages"]["work1"][key] = j["stages"]["work1"][key].get<double>() * 10;
  std::ofstream(two) << j.dump();
  Output o = graspflow("check " + kGraphs + "busy_chain.yaml --predict " + two + " --predict " + one +
                       " --predict-workers 1,2 --predict-depths 1");
  ASSERT_EQ(o.status, 0) << o.text;
  const size_t first = o.text.find("predicted from " + one + " (graph 'busy_chain' at depth 1, 1 workers");
  const size_t second = o.text.find("predicted from " + two + " (graph 'busy_chain' at depth 4, 2 workers");
  ASSERT_NE(first, std::string::npos) << o.text;
  ASSERT_NE(second, std::string::npos) << o.text;
  EXPECT_LT(first, second) << "the worker counts in the order asked";
  std::map<int, double> fps;  // by workers, at depth 1
  std::istringstream lines(o.text);
  for (std::string line; std::getline(lines, line);) {
    int d = 0, w = 0;
    double f = 0;
    if (std::sscanf(line.c_str(), " %d %d %lf", &d, &w, &f) == 3) fps[w] = f;
  }
  ASSERT_EQ(fps.size(), 2u) << o.text;
  EXPECT_LT(fps[2], fps[1] * 0.7) << o.text;
}

// graphs/supersede.yaml: the frames the planner passed for a newer one are counted apart, in
// the summary and in the stats, and every completed frame was planned or superseded.
TEST_F(CliTest, SupersededFramesAreCountedApartFromDropsAndSkips) {
  const std::string stats = (dir_ / "stats.json").string();
  Output o = graspflow("run " + kGraphs + "supersede.yaml --set camera.frames=150 --stats-json " + stats);
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("superseded at plan: "), std::string::npos) << o.text;
  auto j = read_json(stats);
  const int planned = j["stages"]["plan"]["frames"], superseded = j["stages"]["plan"]["superseded"];
  EXPECT_GT(superseded, 0);
  EXPECT_EQ(planned + superseded, j["frames_completed"].get<int>());
  EXPECT_EQ(j["stages"]["check"]["skipped"].get<int>(), superseded) << "what the planner passed, the check skips";
  EXPECT_EQ(j["frames_failed"], 0);
}

TEST_F(CliTest, TraceIsChromeTraceJsonWithASlicePerStagePerFrameAndATrackPerWorker) {
  const std::string trace = (dir_ / "trace.json").string();
  Output o = graspflow("run " + kGraphs + "busy_chain.yaml --frames 10 --quiet --trace " + trace);
  ASSERT_EQ(o.status, 0) << o.text;
  auto j = read_json(trace);
  int slices = 0, work_on_workers = 0;
  std::set<int> tracks;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] == "X") {
      ++slices;
      tracks.insert(e["tid"].get<int>());
      if (e["name"] != "source" && e["tid"].get<int>() >= 1) ++work_on_workers;
      EXPECT_TRUE(e["args"].contains("frame"));
    }
  }
  EXPECT_EQ(slices, 10 * 10);  // 10 stages, 10 frames
  EXPECT_EQ(work_on_workers, 9 * 10);
  EXPECT_TRUE(tracks.count(0));  // the source's track
  EXPECT_LE(tracks.size(), 3u);  // source + 2 workers
}

TEST_F(CliTest, CheckAcceptsEveryShippedGraph) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kGraphs)) {
    if (entry.path().extension() != ".yaml") continue;
    Output o = graspflow("check " + entry.path().string());
    EXPECT_EQ(o.status, 0) << entry.path() << "\n" << o.text;
    ++checked;
  }
  EXPECT_GE(checked, 5) << "graphs/ holds the shipped graphs: busy_chain, towel_corners, towel_grasp, ...";
}

TEST_F(CliTest, CheckListsThePartsOfASplitGraphAndDotBoxesEach) {
  Output o = graspflow("check " + kGraphs + "split_ticks.yaml");
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("split into 3 processes"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("  work           work, fault\n"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("  link work -> sink on GRASPFLOW_PART/split_ticks/work/sink: fault.out (tick)"),
            std::string::npos)
      << o.text;
  Output d = graspflow("dot " + kGraphs + "split_ticks.yaml");
  ASSERT_EQ(d.status, 0) << d.text;
  EXPECT_NE(d.text.find("subgraph \"cluster_work\" {\n    label=\"process work\"; style=dashed;\n    \"work\""),
            std::string::npos)
      << d.text;
}

TEST_F(CliTest, ProcessNamesAPartOfASplitGraphOrIsRefused) {
  Output none = graspflow("run " + kGraphs + "busy_chain.yaml --process main");
  EXPECT_EQ(none.status, 2) << none.text;
  EXPECT_NE(none.text.find("--process main: the graph is not split"), std::string::npos) << none.text;
  Output unknown = graspflow("run " + kGraphs + "split_ticks.yaml --process nowhere");
  EXPECT_EQ(unknown.status, 2) << unknown.text;
  EXPECT_NE(unknown.text.find("graph 'split_ticks' has no such part (its parts: source, work, sink)"),
            std::string::npos)
      << unknown.text;
  // Without --process the parts all run here, and it says so.
  Output whole = graspflow("run " + kGraphs + "split_ticks.yaml --frames 20");
  EXPECT_EQ(whole.status, 0) << whole.text;
  EXPECT_NE(whole.text.find("the graph's parts (source, work, sink) all run in this process"), std::string::npos)
      << whole.text;
  EXPECT_NE(whole.text.find("19 frames completed"), std::string::npos) << whole.text;
}

TEST_F(CliTest, AFolderGivenAsTheGraphIsNamedAsOne) {
  Output o = graspflow("check " + dir_.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.text.find(dir_.string() + ": error: is a folder, not a graph file"), std::string::npos) << o.text;
}

TEST_F(CliTest, AnUnknownSubcommandIsAUsageError) {
  Output o = graspflow("frobnicate --help");
  EXPECT_EQ(o.status, 2) << o.text;
  EXPECT_NE(o.text.find("frobnicate"), std::string::npos) << o.text;
}

TEST_F(CliTest, TactileCommandsSayWhatIsMissing) {
  Output bare = graspflow("tactile");
  EXPECT_EQ(bare.status, 2) << bare.text;
  Output no_data = graspflow("tactile train --data /nonexistent/recordings --out " + write("m.yml", ""));
  EXPECT_EQ(no_data.status, 2) << no_data.text;
  EXPECT_NE(no_data.text.find("/nonexistent/recordings: no such folder"), std::string::npos) << no_data.text;
  Output no_model = graspflow("tactile eval --model /nonexistent/model.yml --data /tmp");
  EXPECT_EQ(no_model.status, 2) << no_model.text;
  EXPECT_NE(no_model.text.find("/nonexistent/model.yml"), std::string::npos) << no_model.text;
  Output help = graspflow("tactile train --help");
  EXPECT_EQ(help.status, 0);
  for (const char* flag : {"--data", "--out", "--seed", "--train-fraction", "--per-material", "--first-s"})
    EXPECT_NE(help.text.find(flag), std::string::npos) << flag << " missing from\n" << help.text;
}

TEST_F(CliTest, CheckReportsEveryErrorWithFileLineAndColumnAndExits2) {
  const std::string bad = write("bad.yaml", "stages:\n  src: { type: debug.counter, params: { frames: x } }\n"
                                            "  w: { type: debug.busy }\n");
  Output o = graspflow("check " + bad);
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.text.find(bad + ":2:"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find(bad + ":3:3: error: stage 'w': required input 'in' (tick) is not connected"),
            std::string::npos)
      << o.text;
  EXPECT_NE(o.text.find("2 errors"), std::string::npos) << o.text;
}

TEST_F(CliTest, RunRefusesABadOverrideBeforeAnyFrame) {
  Output o = graspflow("run " + kGraphs + "busy_chain.yaml --depth 100");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.text.find("command line: --depth 100: error: pipeline: parameter 'depth' = 100 is out of range"),
            std::string::npos)
      << o.text;
  EXPECT_EQ(o.text.find("frames completed"), std::string::npos);
}

TEST_F(CliTest, RunFailsWithExit1NamingStageAndFrame) {
  const std::string g = write("fail.yaml", R"(
pipeline: { on_error: stop }
stages:
  src:  { type: debug.counter, params: { frames: 50 } }
  fail: { type: debug.fail_on, in: { in: src.out }, params: { frames: "4" } }
)");
  Output o = graspflow("run " + g);
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("run failed: stage 'fail' failed on frame 4: failing on purpose"), std::string::npos)
      << o.text;
}

// A video cut short: the frames before the cut go through the graph, then the run fails with
// exit 1 naming the file and the frame; the summary's figures come first.
TEST_F(CliTest, ATruncatedVideoEndsTheRunWithExit1NamingTheFrameWhereItEnds) {
  const std::string whole = (dir_ / "whole.avi").string(), cut = (dir_ / "cut.avi").string();
  {
    cv::VideoWriter out(whole, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(160, 120));
    ASSERT_TRUE(out.isOpened());
    for (int i = 0; i < 40; ++i) out.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 5, 100, 50)));
  }
  const auto size = fs::file_size(whole);
  fs::copy_file(whole, cut);
  fs::resize_file(cut, size / 2);
  const std::string g = write("video.yaml", R"(
stages:
  capture: { type: capture.video }
  segment: { type: segment.chroma_key, in: { image: capture.left } }
)");
  Output o = graspflow("run " + g + " --set capture.path=" + cut);
  EXPECT_EQ(o.status, 1) << o.text;
  const auto at = o.text.find(": the file is truncated or corrupt at frame ");
  ASSERT_NE(at, std::string::npos) << o.text;
  const int n = std::stoi(o.text.substr(at + 44));
  EXPECT_GT(n, 5);
  EXPECT_LT(n, 40);
  EXPECT_NE(o.text.find("run failed: stage 'capture' failed on frame " + std::to_string(n) + ": " + cut + ": read " +
                        std::to_string(n) + " of 40 frames"),
            std::string::npos)
      << o.text;
  EXPECT_NE(o.text.find(std::to_string(n) + " frames completed"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find("[mjpeg @"), std::string::npos) << "FFmpeg's own messages are silenced: " << o.text;

  Output whole_run = graspflow("run " + g + " --set capture.path=" + whole + " --set capture.start_frame=35");
  EXPECT_EQ(whole_run.status, 0) << whole_run.text;
  EXPECT_NE(whole_run.text.find("5 frames completed"), std::string::npos) << whole_run.text;
  Output tolerated = graspflow("run " + g + " --set capture.path=" + cut + " --set capture.allow_truncated=true");
  EXPECT_EQ(tolerated.status, 0) << tolerated.text;
  EXPECT_NE(tolerated.text.find("(allow_truncated: ending there)"), std::string::npos) << tolerated.text;
}

// An output that carried nothing on some frames is named with its count in the summary and in
// --stats-json, so that a detector that found nothing is not hidden behind "completed".
TEST_F(CliTest, TheSummaryCountsTheFramesOnWhichEachOutputCarriedSomething) {
  const std::string g = write("silent.yaml", R"(
stages:
  src:    { type: debug.counter, params: { frames: 10 } }
  finder: { type: debug.fail_on, in: { in: src.out }, params: { silent: "0,3,4,9" } }
  never:  { type: debug.fail_on, in: { in: src.out }, params: { silent: "0,1,2,3,4,5,6,7,8,9" } }
)");
  const std::string stats = (dir_ / "stats.json").string();
  Output o = graspflow("run " + g + " --stats-json " + stats);
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("10 frames completed"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("finder.out                             6 of 10 frames\n"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("never.out                              0 of 10 frames: nothing on any"), std::string::npos)
      << o.text;
  EXPECT_EQ(o.text.find("src.out "), std::string::npos) << "an output that carried something on every frame: " << o.text;
  auto j = read_json(stats);
  EXPECT_EQ(j["stages"]["finder"]["outputs_carried"]["out"], 6);
  EXPECT_EQ(j["stages"]["never"]["outputs_carried"]["out"], 0);
  EXPECT_EQ(j["stages"]["src"]["outputs_carried"]["out"], 10);
}

TEST_F(CliTest, StagesListsEveryTypeWithPortsParamsAndConcurrency) {
  Output o = graspflow("stages");
  ASSERT_EQ(o.status, 0);
  for (const char* type : {"debug.counter", "debug.busy", "debug.check_order", "debug.fail_on"})
    EXPECT_NE(o.text.find(type), std::string::npos) << type;
  Output busy = graspflow("stages debug.busy");
  EXPECT_NE(busy.text.find("parallel; serial when serial is true"), std::string::npos) << busy.text;
  EXPECT_NE(busy.text.find("jitter_ms"), std::string::npos);
  EXPECT_NE(busy.text.find("[0, 60000]"), std::string::npos);
  EXPECT_NE(busy.text.find("tick"), std::string::npos);
  EXPECT_EQ(graspflow("stages no.such").status, 2);
}

TEST_F(CliTest, DotDrawsEveryStageAndEdge) {
  Output o = graspflow("dot " + kGraphs + "busy_chain.yaml");
  ASSERT_EQ(o.status, 0);
  EXPECT_EQ(o.text.rfind("digraph \"busy_chain\" {", 0), 0u) << o.text;
  EXPECT_NE(o.text.find("\"work8\" -> \"check\""), std::string::npos);
  EXPECT_NE(o.text.find("\"check\" [label=\"check\\ndebug.check_order\", style=bold]"), std::string::npos) << o.text;
}

TEST_F(CliTest, SigintDrainsTheFramesInFlightAndExits0) {
  const std::string g = write("endless.yaml", R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 0, rate: 200 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 4, mode: sleep } }
  check: { type: debug.check_order, in: { in: work.out }, params: { consecutive: true } }
)");
  const std::string stats = (dir_ / "stats.json").string();
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(GRASPFLOW_BIN, GRASPFLOW_BIN, "run", g.c_str(), "--quiet", "--stats-json", stats.c_str(), nullptr);
    _exit(127);
  }
  wait_until_signals_are_watched(pid);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  kill(pid, SIGINT);
  int raw = 0;
  waitpid(pid, &raw, 0);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 0);
  auto j = read_json(stats);
  EXPECT_GT(j["frames_completed"].get<int>(), 20);
  EXPECT_EQ(j["frames_completed"], j["frames_admitted"]);
  EXPECT_EQ(j["frames_failed"], 0);
  EXPECT_EQ(j["frames_dropped"], 0);
}

TEST_F(CliTest, SecondSigintStopsAtOnce) {
  const std::string g = write("slow.yaml", R"(
pipeline: { depth: 2, workers: 1 }
stages:
  src:  { type: debug.counter, params: { frames: 0 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 5000, mode: sleep } }
)");
  int err[2];
  ASSERT_EQ(pipe(err), 0);
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(err[1], STDERR_FILENO);
    close(err[0]);
    execl(GRASPFLOW_BIN, GRASPFLOW_BIN, "run", g.c_str(), "--quiet", nullptr);
    _exit(127);
  }
  close(err[1]);
  wait_until_signals_are_watched(pid);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);  // would drain two 5 s frames
  // Standard signals do not queue: wait until the first one was taken before sending the next.
  std::string said;
  char buf[256];
  while (said.find("draining") == std::string::npos) {
    const ssize_t n = read(err[0], buf, sizeof buf);
    if (n <= 0) break;
    said.append(buf, static_cast<size_t>(n));
  }
  EXPECT_NE(said.find("interrupted, draining the frames in flight"), std::string::npos) << said;
  const auto sent = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  int raw = 0;
  waitpid(pid, &raw, 0);
  close(err[0]);
  const auto waited = std::chrono::steady_clock::now() - sent;
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 130);
  EXPECT_LT(waited, std::chrono::seconds(3));
}

TEST_F(CliTest, HelpListsEverySubcommandAndFlag) {
  Output o = graspflow("--help");
  EXPECT_EQ(o.status, 0);
  for (const char* word : {"run", "check", "stages", "dot", "synth", "eval"})
    EXPECT_NE(o.text.find(word), std::string::npos);
  Output r = graspflow("run --help");
  for (const char* flag : {"--frames", "--depth", "--workers", "--set", "--stats-json", "--trace", "--mode", "--process"})
    EXPECT_NE(r.text.find(flag), std::string::npos) << flag;
}

}  // namespace

namespace {

TEST_F(CliTest, DocsStagesListsEveryRegisteredStageType) {
  std::ifstream in(std::string(GRASPFLOW_SOURCE_DIR) + "/docs/stages.md");
  std::stringstream docs;
  docs << in.rdbuf();
  Output o = graspflow("stages");
  std::istringstream lines(o.text);
  int types = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == ' ') continue;
    const std::string type = line.substr(0, line.find(' '));
    ++types;
    EXPECT_NE(docs.str().find("### `" + type + "`"), std::string::npos) << type << " is not in docs/stages.md";
  }
  EXPECT_GE(types, 4);
}

}  // namespace

namespace {

TEST_F(CliTest, ProgressLineIsDrawnOnATerminalOnly) {
  // script(1) gives the command a pseudo-terminal, as a person's shell would.
  const std::string run = std::string(GRASPFLOW_BIN) + " run " + kGraphs + "busy_chain.yaml --frames 150";
  Output tty = graspflow_shell("script -qec '" + run + "' /dev/null");
  ASSERT_EQ(tty.status, 0) << tty.text;
  EXPECT_NE(tty.text.find("frames/s | in flight "), std::string::npos) << tty.text;
  EXPECT_NE(tty.text.find("| dropped 0 | failed 0"), std::string::npos) << tty.text;
  Output pipe = graspflow("run " + kGraphs + "busy_chain.yaml --frames 150");
  EXPECT_EQ(pipe.text.find("frames/s | in flight "), std::string::npos) << pipe.text;
}

}  // namespace

namespace {

TEST_F(CliTest, DotLabelsNonDefaultQueuesWithALineBreak) {
  Output o = graspflow("dot " + kGraphs + "drop_frames.yaml");
  ASSERT_EQ(o.status, 0);
  EXPECT_NE(o.text.find("\"work\" -> \"check\" [label=\"out → in\\n2, block\"]"), std::string::npos) << o.text;
}

}  // namespace

namespace {

TEST_F(CliTest, TowelGraphWritesItsPicturesAndFilesForTools) {
  const std::string out = (dir_ / "debug").string();
  // On the flat towel, which shows a corner in every frame, so that stereo runs on frame 4.
  std::ifstream shipped(kGraphs + "towel_corners.yaml");
  std::string text((std::istreambuf_iterator<char>(shipped)), std::istreambuf_iterator<char>());
  const std::string capture =
      "{ type: capture.synthetic_towel, process: perception, params: { views: 16, step_deg: 12, grip: corner } }";
  ASSERT_NE(text.find(capture), std::string::npos) << "the shipped graph's capture line changed";
  text.replace(text.find(capture), capture.size(), "{ type: capture.flat_towel, process: perception, params: { views: 16 } }");
  const std::string graph = write("flat.yaml", text);
  Output o = graspflow("run " + graph + " --frames 5 --set flow.debug_dir=" + out + " --set stereo.debug_dir=" + out +
                       " --set corners.debug_dir=" + out);
  ASSERT_EQ(o.status, 0) << o.text;
  // The summary ends with what the graph found: the views with a corner, the grasps, the pictures.
  EXPECT_NE(o.text.find("what the graph found:\n"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("corners: wrote 5 files to " + out + "/"), std::string::npos) << o.text;
  // Border classification needs a history: the flat towel's corners come from the fourth view on.
  EXPECT_NE(o.text.find("found_corners: on 2 of 5 frames\n    frame 3: 2 corners: tip ("), std::string::npos)
      << o.text;
  EXPECT_NE(o.text.find("planned_grasps: on "), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("in the camera frame"), std::string::npos) << o.text;
  EXPECT_TRUE(fs::exists(dir_ / "debug" / "corners_000004.png"));
  EXPECT_TRUE(fs::exists(dir_ / "debug" / "flow_000001.png"));
  // Middlebury .flo: the float 202021.25, then width and height.
  std::ifstream flo(dir_ / "debug" / "flow_000003.flo", std::ios::binary);
  float magic = 0;
  int32_t size[2] = {};
  flo.read(reinterpret_cast<char*>(&magic), 4);
  flo.read(reinterpret_cast<char*>(size), 8);
  EXPECT_FLOAT_EQ(magic, 202021.25f);
  EXPECT_EQ(size[0], 1632);
  EXPECT_EQ(size[1], 1224);
  // Disparity x 16 as a 16-bit PNG: IHDR's bit depth byte is 16.
  std::ifstream png(dir_ / "debug" / "disparity16_000004.png", std::ios::binary);
  char header[25] = {};
  png.read(header, sizeof header);
  ASSERT_TRUE(png) << "no disparity16_000004.png";
  EXPECT_EQ(std::string(header + 12, 4), "IHDR");
  EXPECT_EQ(static_cast<int>(header[24]), 16);
}

}  // namespace

namespace {

// Projects a point of the left camera's frame through a rectified 3x4 projection matrix.
cv::Point2d project(const cv::Mat& P, const cv::Vec3d& X) {
  const cv::Mat x = P * (cv::Mat_<double>(4, 1) << X[0], X[1], X[2], 1);
  return {x.at<double>(0) / x.at<double>(2), x.at<double>(1) / x.at<double>(2)};
}

TEST_F(CliTest, SynthWritesSequencesWhoseTruthAgreesWithTheirCalibration) {
  const std::string data = (dir_ / "data").string();
  Output o = graspflow("synth --out " + data + " --towels 1 --trials 2 --views 2 --width 480 --height 360 --seed 4");
  ASSERT_EQ(o.status, 0) << o.text;
  for (const char* seq : {"towel_000_trial_0", "towel_000_trial_1"}) {
    const fs::path dir = fs::path(data) / seq;
    for (const char* f : {"left/000001.jpg", "right/000001.jpg", "depth/000001.png", "frames.yml", "scene.yml"})
      EXPECT_TRUE(fs::exists(dir / f)) << (dir / f);
    cv::FileStorage calibration((dir / "calibration.yml").string(), cv::FileStorage::READ);
    cv::Mat P1, P2;
    calibration["P1"] >> P1;
    calibration["P2"] >> P2;
    ASSERT_EQ(P1.size(), cv::Size(4, 3));
    cv::FileStorage truth((dir / "truth.yml").string(), cv::FileStorage::READ);
    int corners = 0;
    for (const cv::FileNode& frame : truth["frames"])
      for (const cv::FileNode& c : frame["corners"]) {
        cv::Vec3d X;
        cv::Vec2f left, right;
        c["position"] >> X;
        c["left"] >> left;
        c["right"] >> right;
        EXPECT_LT(cv::norm(project(P1, X) - cv::Point2d(left[0], left[1])), 0.5);
        EXPECT_LT(cv::norm(project(P2, X) - cv::Point2d(right[0], right[1])), 0.5);
        ++corners;
      }
    EXPECT_EQ(corners, 2 * 4) << "two views of four corners";
    // Where the gripper holds the towel, as the robot knows it: for the corner-held trial, the
    // held corner's own place in the image.
    cv::FileStorage frames((dir / "frames.yml").string(), cv::FileStorage::READ);
    std::vector<float> grips;
    frames["frames"][1]["grips"] >> grips;
    ASSERT_EQ(grips.size(), 2u) << seq;
    if (std::string(seq) == "towel_000_trial_1")
      for (const cv::FileNode& c : truth["frames"][1]["corners"])
        if (static_cast<int>(c["held"]) == 1) {
          cv::Vec2f left;
          c["left"] >> left;
          EXPECT_LT(cv::norm(cv::Point2f(grips[0], grips[1]) - cv::Point2f(left[0], left[1])), 3.0);
        }
  }
  // The same seed writes the same images.
  const std::string again = (dir_ / "again").string();
  ASSERT_EQ(graspflow("synth --out " + again + " --towels 1 --trials 1 --views 1 --width 480 --height 360 --seed 4 --format png")
                .status, 0);
  const std::string third = (dir_ / "third").string();
  ASSERT_EQ(graspflow("synth --out " + third + " --towels 1 --trials 1 --views 1 --width 480 --height 360 --seed 4 --format png")
                .status, 0);
  const cv::Mat a = cv::imread(again + "/towel_000_trial_0/left/000000.png");
  const cv::Mat b = cv::imread(third + "/towel_000_trial_0/left/000000.png");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
}

TEST_F(CliTest, EvalScoresEveryVisibleCornerOfTheTestSplitOnce) {
  const std::string data = (dir_ / "data").string();
  ASSERT_EQ(graspflow("synth --out " + data + " --towels 2 --trials 2 --views 3 --width 480 --height 360 --seed 2")
                .status, 0);
  const std::string json = (dir_ / "eval.json").string(), detections = (dir_ / "detections.json").string();
  Output o = graspflow("eval --graph " + kGraphs + "towel_corners.yaml --dataset " + data + " --json " + json +
                       " --detections " + detections + " --train-fraction 0.5");
  ASSERT_EQ(o.status, 0) << o.text;
  for (const char* method : {"BC+RANSAC", "RANSAC", "BC+Harris", "Harris"}) EXPECT_NE(o.text.find(method), std::string::npos);
  // Towel 0 trains the Harris baselines; towel 1 is the test split: its visible corners are the
  // positives, so every method's TP + FN is their number.
  int visible = 0;
  for (const char* seq : {"towel_001_trial_0", "towel_001_trial_1"}) {
    cv::FileStorage truth(data + "/" + seq + "/truth.yml", cv::FileStorage::READ);
    for (const cv::FileNode& frame : truth["frames"])
      for (const cv::FileNode& c : frame["corners"]) visible += static_cast<int>(c["visible"]);
  }
  const nlohmann::json j = read_json(json);
  EXPECT_EQ(j["first_corner"]["test_images"], 6);
  EXPECT_EQ(j["second_corner"]["test_images"], 3) << "the trial held by a corner";
  for (const auto& [method, m] : j["first_corner"]["methods"].items()) {
    EXPECT_EQ(m["tp"].get<int>() + m["fn"].get<int>(), visible) << method;
    const double p = m["precision"].get<double>();
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
  }
  // Border classification against the hem maps synth wrote: every classified outline point is
  // on a hem or a fold or neither, and no more are in B_t than were counted.
  const nlohmann::json& outline = j["outline"];
  ASSERT_TRUE(outline.is_object()) << "the hem maps were not scored";
  EXPECT_GT(outline["hem_points"].get<int>(), 0);
  EXPECT_LE(outline["hem_in_border"].get<int>(), outline["hem_points"].get<int>());
  EXPECT_LE(outline["fold_in_border"].get<int>(), outline["fold_points"].get<int>());
  // Every frame of every sequence, each with its truth, in --detections.
  const nlohmann::json d = read_json(detections);
  ASSERT_EQ(d["frames"].size(), 12u);
  int visible_listed = 0;
  for (const auto& f : d["frames"]) {
    EXPECT_EQ(f["truth"].size(), 4u);
    if (f["sequence"].get<std::string>().rfind("towel_001", 0) == 0)
      for (const auto& c : f["truth"]) visible_listed += c["visible"].get<bool>();
  }
  EXPECT_EQ(visible_listed, visible);

  Output missing = graspflow("eval --graph " + kGraphs + "towel_corners.yaml --dataset " + (dir_ / "nothing").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.text.find("dataset.yml"), std::string::npos) << missing.text;
  Output bad_set = graspflow("eval --graph " + kGraphs + "towel_corners.yaml --dataset " + data +
                             " --set border.no_such_param=1");
  EXPECT_EQ(bad_set.status, 2);
  EXPECT_NE(bad_set.text.find("no_such_param"), std::string::npos) << bad_set.text;
}

TEST_F(CliTest, SynthWritesTheTrueFlowAndEvalRunsOnIt) {
  const std::string data = (dir_ / "data").string();
  ASSERT_EQ(graspflow("synth --out " + data + " --towels 1 --trials 1 --views 4 --width 480 --height 360 --seed 3"
                      " --flow-truth").status, 0);
  const std::string seq = data + "/towel_000_trial_0/flow/";
  EXPECT_FALSE(fs::exists(seq + "000000.flo")) << "view 0 has no previous view";
  for (const char* name : {"000001.flo", "000002.flo", "000003.flo"}) EXPECT_TRUE(fs::exists(seq + name)) << name;
  // On the true flow, eval scores the detector; on DIS, it also scores DIS against the truth.
  Output o = graspflow("eval --graph " + kGraphs + "towel_corners_flow_truth.yaml --dataset " + data +
                       " --train-fraction 0");
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("Border classification against the hem truth"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find("against the true flow"), std::string::npos) << "the truth is not scored against itself";
  const std::string json = (dir_ / "dis.json").string();
  o = graspflow("eval --graph " + kGraphs + "towel_corners.yaml --dataset " + data + " --train-fraction 0 --json " + json);
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("The graph's flow against the true flow"), std::string::npos) << o.text;
  const nlohmann::json flow = read_json(json)["flow_error"];
  ASSERT_TRUE(flow.is_object());
  EXPECT_GT(flow["band"]["pixels"].get<int>(), 0);
  EXPECT_LT(flow["band"]["pixels"].get<int>(), flow["towel"]["pixels"].get<int>()) << "the band is part of the towel";
  EXPECT_GT(flow["towel"]["median_px"].get<double>(), 0.0) << "DIS is not exact";
  EXPECT_LT(flow["towel"]["median_px"].get<double>(), 5.0) << "but it tracks the cloth";
  // A missing flow file fails the run and names it.
  fs::remove(seq + "000002.flo");
  Output missing = graspflow("eval --graph " + kGraphs + "towel_corners_flow_truth.yaml --dataset " + data);
  EXPECT_EQ(missing.status, 1) << missing.text;
  EXPECT_NE(missing.text.find("000002.flo: no such file"), std::string::npos) << missing.text;
}

TEST_F(CliTest, SpreadGarmentsAreSynthesisedLearnedAndScoredAsTable1) {
  const std::string train = (dir_ / "train").string(), test = (dir_ / "test").string();
  const std::string models = (dir_ / "models.yaml").string(), json = (dir_ / "eval.json").string();
  Output made = graspflow("synth --scene spread_garments --out " + train + " --garments 2 --seed 4");
  ASSERT_EQ(made.status, 0) << made.text;
  EXPECT_NE(made.text.find("wrote 8 spread garments (2 of each of 4 categories)"), std::string::npos) << made.text;
  ASSERT_EQ(graspflow("synth --scene spread_garments --out " + test + " --garments 1 --seed 5").status, 0);
  Output learned = graspflow("garments train --data " + train + " --out " + models);
  ASSERT_EQ(learned.status, 0) << learned.text;
  Output scored = graspflow("garments eval --models " + models + " --data " + test + " --json " + json);
  ASSERT_EQ(scored.status, 0) << scored.text;
  EXPECT_NE(scored.text.find("Table 1 of source 003"), std::string::npos) << scored.text;
  const nlohmann::json j = read_json(json);
  for (const char* c : {"towel", "trousers", "short_sleeved_shirt", "long_sleeved_shirt"}) {
    EXPECT_EQ(j["categories"][c]["images"], 1) << c;
    EXPECT_EQ(j["categories"][c]["segmented"], 1) << c;
    EXPECT_GT(j["categories"][c]["segmentation_iou"].get<double>(), 0.95) << c;
    EXPECT_LT(j["categories"][c]["median_cm"].get<double>(), 1.5) << c << ": models from two outlines each";
  }
  // Options of the other scene are refused, and a folder that is no data set is named.
  Output mixed = graspflow("synth --scene spread_garments --out " + train + " --towels 3");
  EXPECT_EQ(mixed.status, 2) << mixed.text;
  EXPECT_NE(mixed.text.find("--towels is an option of --scene hanging_towels"), std::string::npos) << mixed.text;
  Output none = graspflow("garments train --data " + dir_.string() + " --out " + models);
  EXPECT_EQ(none.status, 2) << none.text;
  EXPECT_NE(none.text.find((dir_ / "images").string() + ": no such folder"), std::string::npos) << none.text;
}

TEST_F(CliTest, MixedPilesAreWrittenInSplitsThatCaptureRgbdDirReads) {
  const std::string out = (dir_ / "piles").string();
  Output made = graspflow("synth --scene mixed --out " + out + " --splits 2,0,1 --seed 3");
  ASSERT_EQ(made.status, 0) << made.text;
  EXPECT_NE(made.text.find("wrote 3 mixed piles (train 2, val 0, test 1)"), std::string::npos) << made.text;
  for (const char* f : {"train/color/000001.png", "train/depth/000001.png", "train/labels/000001.png",
                        "train/truth/000001.yml", "train/intrinsics.yml", "test/color/000000.png", "dataset.yml"})
    EXPECT_TRUE(fs::exists(dir_ / "piles" / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "piles" / "test" / "color" / "000001.png"));
  const cv::Mat depth = cv::imread((dir_ / "piles/train/depth/000000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16U);
  EXPECT_EQ(depth.size(), cv::Size(640, 480));
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi);
  EXPECT_GT(hi, 700) << "the table, 0.72 to 0.78 m away, in millimetres";
  EXPECT_LT(hi, 800);
  // The test split is an RGB-D recording as capture.rgbd_dir reads it.
  const std::string graph = (dir_ / "rgbd.yaml").string();
  std::ofstream(graph) << "stages:\n  cam: { type: capture.rgbd_dir, params: { dir: " << out << "/test } }\n";
  Output ran = graspflow("run " + graph);
  EXPECT_EQ(ran.status, 0) << ran.text;
  EXPECT_NE(ran.text.find("admitted 1, completed 1"), std::string::npos) << ran.text;
  Output bad = graspflow("synth --scene mixed --out " + out + " --splits 5,5");
  EXPECT_EQ(bad.status, 2) << bad.text;
  EXPECT_NE(bad.text.find("--splits is three counts"), std::string::npos) << bad.text;
  Output other = graspflow("synth --scene mixed --out " + out + " --garments 3");
  EXPECT_EQ(other.status, 2) << other.text;
}

TEST_F(CliTest, TheOverlapCurveOfFig4FallsFastestForRiou) {
  const std::string table = (dir_ / "fig4.tsv").string();
  Output made = graspflow("detector overlaps --out " + table);
  ASSERT_EQ(made.status, 0) << made.text;
  std::ifstream in(table);
  std::string line;
  std::map<int, std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    int deg = 0;
    fields >> deg;
    std::vector<double> v(6);
    for (double& x : v) fields >> x;
    rows[deg] = v;
  }
  ASSERT_EQ(rows.size(), 181u);
  // Columns: iou, ariou, riou, giou, griou, gariou. At 90 degrees RIoU and ArIoU are 0, the
  // exact IoU not; at 10 degrees RIoU has fallen most.
  EXPECT_NEAR(rows[90][2], 0, 1e-9);
  EXPECT_NEAR(rows[90][1], 0, 1e-9);
  EXPECT_GT(rows[90][0], 0.1);
  EXPECT_LT(rows[10][2], rows[10][1]);
  EXPECT_LT(rows[10][2], rows[10][0]);
  EXPECT_NEAR(rows[0][2], rows[0][0], 1e-4) << "parallel boxes: RIoU is the exact IoU";
  EXPECT_NEAR(rows[180][2], rows[0][2], 1e-9) << "a half turn is the same box";
}

TEST_F(CliTest, TheDetectorTrainsResumesAndIsScoredAsTable1) {
  const std::string data = (dir_ / "piles").string(), model = (dir_ / "tiny.pt").string();
  ASSERT_EQ(graspflow("synth --scene mixed --out " + data + " --splits 3,0,2 --seed 9").status, 0);
  Output trained = graspflow("detector train --data " + data + " --out " + model +
                             " --loss mse --measure ariou --epochs 2 --stop-after 1 --batch 2 --threads 1");
  ASSERT_EQ(trained.status, 0) << trained.text;
  EXPECT_NE(trained.text.find("trained 1 epochs"), std::string::npos) << trained.text;
  Output resumed = graspflow("detector train --data " + data + " --out " + model + " --loss mse --measure ariou "
                             "--epochs 2 --batch 2 --threads 1 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.text;
  EXPECT_NE(resumed.text.find("trained 1 epochs"), std::string::npos) << resumed.text;
  std::ifstream history(model + ".history.tsv");
  int rows = 0;
  for (std::string line; std::getline(history, line);) rows += !line.empty() && line[0] != '#';
  EXPECT_EQ(rows, 2);
  // The shipped model beside it: Table 1 has the rows of both, each by its own measure.
  const std::string json = (dir_ / "eval.json").string();
  Output scored = graspflow("detector eval --data " + data + " --model " + model + " --model " +
                            std::string(GRASPFLOW_SOURCE_DIR) + "/models/mixed_detector.pt --json " + json);
  EXPECT_NE(scored.text.find("Table 1 of source 004"), std::string::npos) << scored.text;
  const nlohmann::json j = read_json(json);
  ASSERT_EQ(j["models"].size(), 2u);
  EXPECT_EQ(j["models"][0]["loss"], "mse");
  EXPECT_EQ(j["models"][0]["measure"], "ariou");
  EXPECT_EQ(j["models"][1]["loss"], "griou");
  EXPECT_GT(j["models"][1]["riou"]["ap50"].get<double>(), 20) << "the shipped model finds objects in fresh piles";
  Output bad = graspflow("detector train --data " + data + " --out " + model + " --loss l2");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.text.find("--loss is mse, gariou or griou"), std::string::npos) << bad.text;
}

TEST_F(CliTest, TheMixedPileGraphRunsAsShippedAndSaysWhatItFound) {
  Output out = graspflow_shell("cd " + std::string(GRASPFLOW_SOURCE_DIR) + " && " + GRASPFLOW_BIN +
                               " run graphs/mixed_pile_detect.yaml --set publish.channel=GRASPFLOW_MIXED_TEST");
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("objects: on 4 of 4 frames"), std::string::npos) << out.text;
}

TEST_F(CliTest, TheHangingGraphsRunAsShippedAndSayWhatTheyFound) {
  const std::string pictures = (dir_ / "hanging").string();
  Output lowest = graspflow_shell("cd " + std::string(GRASPFLOW_SOURCE_DIR) + " && " + GRASPFLOW_BIN +
                                  " run graphs/hanging_lowest_point.yaml --frames 2 --set publish.channel=GRASPFLOW_HANGING_TEST"
                                  " --set segment.debug_dir=" + pictures + " --set lowest.debug_dir=" + pictures);
  ASSERT_EQ(lowest.status, 0) << lowest.text;
  EXPECT_NE(lowest.text.find("grasps: on 2 of 2 frames"), std::string::npos) << lowest.text;
  EXPECT_TRUE(fs::exists(pictures + "/cone_000001.png") && fs::exists(pictures + "/lowest_000001.png")) << lowest.text;
  Output outline = graspflow_shell("cd " + std::string(GRASPFLOW_SOURCE_DIR) + " && " + GRASPFLOW_BIN +
                                   " run graphs/hanging_outline.yaml --frames 2 --set publish.channel=GRASPFLOW_HANGING_TEST"
                                   " --set outline.debug_dir=" + pictures + " --set outline.max_candidates=2");
  ASSERT_EQ(outline.status, 0) << outline.text;
  EXPECT_NE(outline.text.find("grasps: on 2 of 2 frames"), std::string::npos) << outline.text;
  EXPECT_NE(outline.text.find("outline: wrote 2 files to " + pictures), std::string::npos) << outline.text;
}

TEST_F(CliTest, TheHangingEvaluationTurnsDecidesAndJudgesByTheCloth) {
  const std::string json = (dir_ / "hanging.json").string(), pictures = (dir_ / "hanging_eval").string();
  Output out = graspflow("hanging eval --trials 2 --threads 2 --views 24 --turn-s 7.2 --width 408 --height 306"
                         " --max-checks 2 --json " + json + " --pictures " + pictures);
  std::ifstream f(json);
  ASSERT_TRUE(f) << out.text;
  const nlohmann::json result = nlohmann::json::parse(f);
  const nlohmann::json& summary = result["summary"];
  // The figures are those of the trials recorded beside them, and the exit status says whether
  // any trial found a graspable outline point.
  int suggested = 0, on_outline = 0, folds = 0, edges = 0, early = 0;
  ASSERT_EQ(result["trials"].size(), 2u);
  for (const nlohmann::json& t : result["trials"]) {
    const int seen = t["views_seen"];
    EXPECT_GE(seen, 1);
    EXPECT_LE(seen, 24);
    if (t["early"]) {
      EXPECT_LT(seen, 24);
      EXPECT_GT(t["fold_views"].get<int>(), 6);
    }
    early += t["early"].get<bool>();
    EXPECT_LE(t["checks"].size(), 2u);
    int suggested_here = 0;
    for (const nlohmann::json& c : t["checks"]) {
      (c["what"] == "fold" ? folds : edges) += 1;
      if (c["graspable"]) {
        EXPECT_GE(c["layers"].get<int>(), 0);
      } else {
        EXPECT_NE(c["rejected_because"].get<std::string>(), "");
      }
      if (c["suggested"]) {
        ++suggested_here;
        EXPECT_TRUE(c["graspable"]);
        on_outline += c["on_outline"].get<bool>();
      }
    }
    EXPECT_LE(suggested_here, 1);
    suggested += suggested_here;
    if (!t["checks"].empty()) {
      EXPECT_TRUE(fs::exists(pictures + "/trial_" + std::to_string(t["trial"].get<int>()) + ".png"));
    }
  }
  EXPECT_EQ(summary["suggested"], suggested);
  EXPECT_EQ(summary["suggested_on_outline"], on_outline);
  EXPECT_EQ(summary["folds_checked"], folds);
  EXPECT_EQ(summary["edges_checked"], edges);
  EXPECT_EQ(summary["early"], early);
  EXPECT_EQ(out.status, suggested > 0 ? 0 : 1) << out.text;
  EXPECT_NE(out.text.find("suggested grasp points on the real outline"), std::string::npos) << out.text;

  Output none = graspflow("hanging eval --views 0");
  EXPECT_EQ(none.status, 2) << none.text;
  EXPECT_NE(none.text.find("--views"), std::string::npos) << none.text;
}

TEST_F(CliTest, TheGarmentGraphRunsAsShippedAndSaysWhatItFound) {
  Output out = graspflow_shell("cd " + std::string(GRASPFLOW_SOURCE_DIR) + " && " + GRASPFLOW_BIN +
                               " run graphs/garment_landmarks.yaml --set publish.channel=GRASPFLOW_GARMENT_TEST");
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("garments: on 4 of 4 frames"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("frame 1: trousers"), std::string::npos) << out.text;
}

}  // namespace
