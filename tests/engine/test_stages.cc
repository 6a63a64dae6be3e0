#include "tests/engine/test_stages.h"

#include <algorithm>
#include <stdexcept>
#include <thread>

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::testing {

using debug::Tick;

PacketLog& PacketLog::get() {
  static PacketLog log;
  return log;
}

void PacketLog::keep(const std::string& key, const Packet& packet) {
  std::lock_guard lock(mutex_);
  auto& list = packets_[key];
  list.insert(std::upper_bound(list.begin(), list.end(), packet.seq(),
                               [](uint64_t seq, const Packet& p) { return seq < p.seq(); }),
              packet);
}

std::vector<Packet> PacketLog::packets(const std::string& key) {
  std::lock_guard lock(mutex_);
  return packets_[key];
}

void PacketLog::clear() {
  std::lock_guard lock(mutex_);
  packets_.clear();
}

ProbeLog& ProbeLog::get() {
  static ProbeLog log;
  return log;
}

void ProbeLog::clear() {
  std::lock_guard lock(mutex_);
  entries_.clear();
  inside_.clear();
  max_inside_.clear();
}

void ProbeLog::record(const std::string& key, std::vector<uint64_t> entry) {
  std::lock_guard lock(mutex_);
  entries_[key].push_back(std::move(entry));
}

std::vector<std::vector<uint64_t>> ProbeLog::entries(const std::string& key) {
  std::lock_guard lock(mutex_);
  return entries_[key];
}

int ProbeLog::enter(const std::string& key) {
  std::lock_guard lock(mutex_);
  int n = ++inside_[key];
  max_inside_[key] = std::max(max_inside_[key], n);
  return n;
}

void ProbeLog::leave(const std::string& key) {
  std::lock_guard lock(mutex_);
  --inside_[key];
}

int ProbeLog::max_inside(const std::string& key) {
  std::lock_guard lock(mutex_);
  return max_inside_[key];
}

ProvenanceLog& ProvenanceLog::get() {
  static ProvenanceLog log;
  return log;
}

void ProvenanceLog::clear() {
  std::lock_guard lock(mutex_);
  frames_.clear();
}

void ProvenanceLog::record(const std::string& key, uint64_t seq, Provenance p) {
  std::lock_guard lock(mutex_);
  frames_[key][seq] = std::move(p);
}

std::map<uint64_t, Provenance> ProvenanceLog::frames(const std::string& key) {
  std::lock_guard lock(mutex_);
  return frames_[key];
}

namespace {

struct Text {
  std::string value;
};

}  // namespace
}  // namespace graspflow::testing

GRASPFLOW_PORT_TYPE(graspflow::testing::Text, "text")

namespace graspflow::testing {
namespace {

/// test.gate: passes its tick on only when seq % every == 0; otherwise carries nothing.
class Gate : public Stage {
 public:
  struct Settings {
    int64_t every = 2;
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::every, "every", "frames", "pass every N-th frame").at_least(1);
    }
  };
  static Contract contract() {
    Contract c("test.gate", "Passes a tick only on multiples of `every`");
    c.input<Tick>("in", "tick");
    c.output<Tick>("out", "the tick, or nothing");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    every_ = static_cast<uint64_t>(settings.every);
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    if (f.seq() % every_ == 0) f.out("out", f.in<Tick>("in"));
    return Status::ok();
  }

 private:
  uint64_t every_ = 2;
};

/// test.join: two required inputs and one optional; fails if they belong to different frames.
/// Records {seq, c present}.
class Join : public Stage {
 public:
  struct Settings {
    std::string log = "join";
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::log, "log", "", "probe log key");
    }
  };
  static Contract contract() {
    Contract c("test.join", "Checks that its inputs belong to one frame");
    c.input<Tick>("a", "tick");
    c.input<Tick>("b", "tick");
    c.optional_input<Tick>("c", "tick, optional");
    c.output<Tick>("out", "a's tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    log_ = settings.log;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    const Tick& a = f.in<Tick>("a");
    const Tick& b = f.in<Tick>("b");
    const Tick* c = f.in_optional<Tick>("c");
    if (a.value != b.value || f.packet("a").seq() != f.seq() || f.packet("b").seq() != f.seq())
      return Status::error("joined packets of frames " + std::to_string(a.value) + " and " + std::to_string(b.value));
    if (c && c->value != a.value) return Status::error("optional input from another frame");
    ProbeLog::get().record(log_, {f.seq(), c ? 1u : 0u});
    f.out("out", a);
    return Status::ok();
  }

 private:
  std::string log_;
};

/// test.window: records the sequence numbers in its window, oldest first (0 marks an empty
/// current entry as UINT64_MAX).
class WindowProbe : public Stage {
 public:
  struct Settings {
    std::string log = "window";
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::log, "log", "", "probe log key");
    }
  };
  static Contract contract() {
    Contract c("test.window", "Records the sequence numbers of its window");
    c.input<Tick>("in", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    log_ = settings.log;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    std::vector<uint64_t> entry{f.seq()};
    for (const Packet& p : f.window("in")) {
      if (!p.empty() && p.get<Tick>().value != p.seq()) return Status::error("window packet mismatch");
      entry.push_back(p.empty() ? UINT64_MAX : p.seq());
    }
    ProbeLog::get().record(log_, entry);
    return Status::ok();
  }

 private:
  std::string log_;
};

/// test.record: a sink that records each frame it sees ({seq, microseconds from its capture to
/// this call}) and how many of its kind run at once; `serial` makes it serial, `ms` holds it
/// (sleeping) per frame.
class Record : public Stage {
 public:
  struct Settings {
    std::string log = "record";
    double ms = 0.0;
    bool serial = false;
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::log, "log", "", "probe log key");
      s.add(&Settings::ms, "ms", "ms", "time held per frame").at_least(0);
      s.add(&Settings::serial, "serial", "", "serial");
    }
  };
  static Contract contract() {
    Contract c("test.record", "Records the frames it sees");
    c.input_any("in", "any packet");
    c.settings<Settings>();
    c.serial_when("serial");
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    log_ = settings.log;
    ms_ = settings.ms;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    const auto waited = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - f.capture_time());
    ProbeLog::get().enter(log_);
    if (ms_ > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(ms_));
    ProbeLog::get().record(log_, {f.seq(), static_cast<uint64_t>(std::max<int64_t>(0, waited.count()))});
    ProbeLog::get().leave(log_);
    return Status::ok();
  }

 private:
  std::string log_;
  double ms_ = 0;
};

/// test.two_out: the tick on two outputs, `first` and `second`; a graph may use either alone.
class TwoOutputs : public Stage {
 public:
  static Contract contract() {
    Contract c("test.two_out", "The tick on two outputs");
    c.input<Tick>("in", "tick");
    c.output<Tick>("first", "the tick");
    c.output<Tick>("second", "the tick plus 1000");
    return c;
  }
  Status process(FrameContext& f) override {
    f.out("first", f.in<Tick>("in"));
    f.out("second", Tick{f.in<Tick>("in").value + 1000});
    return Status::ok();
  }
};

/// test.keep: a sink that keeps every packet it gets in PacketLog under its `log` key.
class Keep : public Stage {
 public:
  struct Settings {
    std::string log = "keep";
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::log, "log", "", "packet log key");
    }
  };
  static Contract contract() {
    Contract c("test.keep", "Keeps the packets it gets");
    c.input_any("in", "any packet");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    log_ = settings.log;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    PacketLog::get().keep(log_, f.packet("in"));
    return Status::ok();
  }

 private:
  std::string log_;
};

/// test.throw: throws on every frame whose sequence number is a multiple of `every`.
class Throw : public Stage {
 public:
  struct Settings {
    int64_t every = 1;
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::every, "every", "frames", "throw on multiples of this").at_least(1);
    }
  };
  static Contract contract() {
    Contract c("test.throw", "Throws from process()");
    c.input<Tick>("in", "tick");
    c.output<Tick>("out", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    every_ = static_cast<uint64_t>(settings.every);
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    if (f.seq() % every_ == 0) throw std::runtime_error("thrown on purpose");
    f.out("out", f.in<Tick>("in"));
    return Status::ok();
  }

 private:
  uint64_t every_ = 1;
};

/// test.slow_open: takes `ms` to open (as a simulated scene does), then passes ticks on.
class SlowOpen : public Stage {
 public:
  struct Settings {
    double ms = 300;
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::ms, "ms", "ms", "how long open() takes").range(0, 60000);
    }
  };
  static Contract contract() {
    Contract c("test.slow_open", "Sleeps in open(), then passes its input on");
    c.input<Tick>("in", "tick");
    c.output<Tick>("out", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(settings.ms));
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    f.out("out", f.in<Tick>("in"));
    return Status::ok();
  }
};

/// test.fail_open: refuses to open with `message`, as a stage whose camera is missing would.
class FailOpen : public Stage {
 public:
  struct Settings {
    std::string message = "refused";
    static void declare(SettingList<Settings>& s) { s.add(&Settings::message, "message", "", "why open fails"); }
  };
  static Contract contract() {
    Contract c("test.fail_open", "Fails to open");
    c.input<Tick>("in", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override { return Status::error(read_settings<Settings>(p).message); }
  Status process(FrameContext&) override { return Status::ok(); }
};

/// test.ticker: a stage the engine also calls between frames. Each frame starts `work_ticks`
/// ticks of work, and the stage is busy until they are done; tick `fail_on_tick` (0: none)
/// fails. At close it records {ticks, whether a tick ever overlapped a process call, ticks of
/// work still left}.
class Ticker : public Stage {
 public:
  struct Settings {
    double tick_ms = 2;
    int64_t work_ticks = 5;
    int64_t fail_on_tick = 0;
    std::string log = "ticker";
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::tick_ms, "tick_ms", "ms", "tick period").range(0.1, 1000);
      s.add(&Settings::work_ticks, "work_ticks", "", "ticks of work each frame starts").at_least(0);
      s.add(&Settings::fail_on_tick, "fail_on_tick", "", "the tick that fails; 0: none").at_least(0);
      s.add(&Settings::log, "log", "", "probe log key");
    }
  };
  static Contract contract() {
    Contract c("test.ticker", "Ticks between frames");
    c.input<Tick>("in", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    settings_ = read_settings<Settings>(p);
    return Status::ok();
  }
  Status process(FrameContext&) override {
    inside_ = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    work_left_ = settings_.work_ticks;
    inside_ = false;
    return Status::ok();
  }
  Clock::duration tick_period() const override {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(settings_.tick_ms));
  }
  Status tick() override {
    overlapped_ = overlapped_ || inside_;
    ++ticks_;
    if (work_left_ > 0) --work_left_;
    if (ticks_ == settings_.fail_on_tick) return Status::error("tick " + std::to_string(ticks_) + " failed");
    return Status::ok();
  }
  bool busy() const override { return work_left_ > 0; }
  Status close() override {
    ProbeLog::get().record(settings_.log, {static_cast<uint64_t>(ticks_), overlapped_ ? 1u : 0u,
                                           static_cast<uint64_t>(work_left_)});
    return Status::ok();
  }

 private:
  Settings settings_;
  // Plain members on purpose: the engine serialises every call into a ticking stage, so
  // ThreadSanitizer would report a tick that ran beside a process call.
  bool inside_ = false, overlapped_ = false;
  int64_t ticks_ = 0, work_left_ = 0;
};

/// test.text_source and test.text_sink: a second payload type, for type-mismatch checks.
class TextSource : public Stage {
 public:
  struct Settings {
    int64_t frames = 3;
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::frames, "frames", "frames", "frames").at_least(0);
    }
  };
  static Contract contract() {
    Contract c("test.text_source", "A source of text");
    c.output<Text>("out", "text");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    frames_ = settings.frames;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    if (n_++ >= frames_) f.end_of_stream();
    else f.out("out", Text{"hello"});
    return Status::ok();
  }

 private:
  int64_t frames_ = 0, n_ = 0;
};

/// The calling thread, as a number for ProbeLog.
uint64_t this_thread_number() { return std::hash<std::thread::id>()(std::this_thread::get_id()); }

/// test.thread_source: a source of `frames` ticks that records {seq, the calling thread}; its
/// calls numbered by `fail_every` (1 in so many, from the first) fail instead.
class ThreadSource : public Stage {
 public:
  struct Settings {
    int64_t frames = 10;
    int64_t fail_every = 0;
    std::string log = "thread_source";
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::frames, "frames", "frames", "frames").at_least(0);
      s.add(&Settings::fail_every, "fail_every", "calls", "fail one call in so many; 0 for none").at_least(0);
      s.add(&Settings::log, "log", "", "probe log key");
    }
  };
  static Contract contract() {
    Contract c("test.thread_source", "A source of ticks that records the thread each call ran on");
    c.output<debug::Tick>("out", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    settings_ = read_settings<Settings>(p);
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    if (n_ >= settings_.frames) {
      f.end_of_stream();
      return Status::ok();
    }
    const int64_t call = n_++;
    if (settings_.fail_every > 0 && call % settings_.fail_every == 0) return Status::error("failing on purpose");
    ProbeLog::get().record(settings_.log, {f.seq(), this_thread_number()});
    f.out("out", debug::Tick{static_cast<uint64_t>(call)});
    return Status::ok();
  }

 private:
  Settings settings_;
  int64_t n_ = 0;
};

/// test.thread_sink: records {seq, the calling thread}.
class ThreadSink : public Stage {
 public:
  struct Settings {
    std::string log = "thread_sink";
    static void declare(SettingList<Settings>& s) { s.add(&Settings::log, "log", "", "probe log key"); }
  };
  static Contract contract() {
    Contract c("test.thread_sink", "Records the thread each call ran on");
    c.input_any("in", "any packet");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    log_ = read_settings<Settings>(p).log;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    ProbeLog::get().record(log_, {f.seq(), this_thread_number()});
    return Status::ok();
  }

 private:
  std::string log_;
};

/// test.provenance: records the frame's provenance as the engine hands it over.
class ProvenanceProbe : public Stage {
 public:
  struct Settings {
    std::string log = "provenance";
    static void declare(SettingList<Settings>& s) { s.add(&Settings::log, "log", "", "provenance log key"); }
  };
  static Contract contract() {
    Contract c("test.provenance", "Records the provenance of the frames it sees");
    c.input_any("in", "any packet");
    c.settings<Settings>();
    c.reads_provenance();
    return c;
  }
  Status open(const Params& p) override {
    log_ = read_settings<Settings>(p).log;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    ProvenanceLog::get().record(log_, f.seq(), f.provenance());
    return Status::ok();
  }

 private:
  std::string log_;
};

/// test.arrived: a source of ticks that arrived from another process, as capture.lcm's do:
/// each continues a record of process "graspflow/camera" (capture at utime 1000 + 10 seq, a
/// call "capture" from 1000 + 10 seq to 1005 + 10 seq, sent at 1006 + 10 seq).
class ArrivedSource : public Stage {
 public:
  static Contract contract() {
    Contract c("test.arrived", "Ticks that continue another process's provenance");
    c.output<Tick>("out", "the tick");
    return c;
  }
  Status process(FrameContext& f) override {
    if (n_ >= 3) {
      f.end_of_stream();
      return Status::ok();
    }
    const int64_t t = 1000 + 10 * static_cast<int64_t>(n_);
    f.continue_provenance(Provenance{t, "graspflow/camera", {{"graspflow/camera", "capture", t, t + 5}}, t + 6});
    f.out("out", Tick{n_++});
    return Status::ok();
  }

 private:
  uint64_t n_ = 0;
};

class TextSink : public Stage {
 public:
  static Contract contract() {
    Contract c("test.text_sink", "Takes text");
    c.input<Text>("in", "text");
    return c;
  }
  Status process(FrameContext&) override { return Status::ok(); }
};

/// test.in_flight: counts frames between its two halves, entered at `probe: enter` and left at
/// `probe: leave`, to check the depth bound from outside the engine.
class InFlightProbe : public Stage {
 public:
  struct Settings {
    std::string probe = "enter";
    std::string log = "in_flight";
    static void declare(SettingList<Settings>& s) {
      s.add(&Settings::probe, "probe", "", "enter or leave").one_of({"enter", "leave"});
      s.add(&Settings::log, "log", "", "probe log key");
    }
  };
  static Contract contract() {
    Contract c("test.in_flight", "Counts frames between an enter and a leave probe");
    c.input<Tick>("in", "tick");
    c.output<Tick>("out", "tick");
    c.settings<Settings>();
    return c;
  }
  Status open(const Params& p) override {
    const auto settings = read_settings<Settings>(p);
    enter_ = settings.probe == "enter";
    log_ = settings.log;
    return Status::ok();
  }
  Status process(FrameContext& f) override {
    if (enter_) ProbeLog::get().enter(log_);
    else ProbeLog::get().leave(log_);
    f.out("out", f.in<Tick>("in"));
    return Status::ok();
  }

 private:
  bool enter_ = true;
  std::string log_;
};

}  // namespace
}  // namespace graspflow::testing

GRASPFLOW_REGISTER_STAGE(graspflow::testing::Gate)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::Join)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::WindowProbe)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::FailOpen)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::Ticker)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::Record)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::Throw)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::Keep)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::TwoOutputs)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::TextSource)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::TextSink)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::InFlightProbe)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::SlowOpen)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::ProvenanceProbe)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::ArrivedSource)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::ThreadSource)
GRASPFLOW_REGISTER_STAGE(graspflow::testing::ThreadSink)
