// The flotilla Python module: scenes, runs and comparisons as the command line has them, results
// as numpy arrays, and formation laws written in Python. The GIL is released while C++ runs; a
// Python law takes it for each evaluation.
#include <pybind11/numpy.h>
#include <cxxabi.h>
#include <pthread.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <mutex>
#include <type_traits>

#include "flotilla/check_report.h"
#include "flotilla/checkpoint.h"
#include "flotilla/formation_video.h"
#include "flotilla/hash.h"
#include "flotilla/law_api.h"
#include "flotilla/law_library.h"
#include "flotilla/law_registry.h"
#include "flotilla/mujoco_call.h"
#include "flotilla/run_session.h"
#include "flotilla/runner.h"
#include "flotilla/settings.h"
#include "flotilla/summary.h"

namespace py = pybind11;

namespace flotilla::python {
namespace {

py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

// "ValueError: message", without the traceback that what() appends (the GIL held)
std::string Short(const py::error_already_set& e) {
  return py::str(e.type().attr("__name__")).cast<std::string>() + ": " + py::str(e.value()).cast<std::string>();
}

// Whether the interpreter is shutting down and this thread is not the one doing it (the main
// thread): CPython ends such a thread (pthread_exit) when it next takes the GIL. Readable without
// the GIL. On the main thread (a __del__ at exit) everything goes on as usual.
bool Ending() {
#if PY_VERSION_HEX >= 0x030D0000
  const bool finalizing = Py_IsFinalizing() != 0;
#else
  const bool finalizing = _Py_IsFinalizing() != 0;
#endif
  return finalizing && gettid() != getpid();
}

// The GIL for a scope, from C++ threads and Python's alike. When CPython ends the thread inside
// (a forced unwind from pthread_exit, while the interpreter finalizes), the thread no longer holds
// the GIL: it is then not released again, which would abort the process.
class Gil {
 public:
  Gil() : state_(PyGILState_Ensure()) {}
  ~Gil() {
    if (!Ending()) PyGILState_Release(state_);
  }
  Gil(const Gil&) = delete;
  Gil& operator=(const Gil&) = delete;

 private:
  PyGILState_STATE state_;
};

// Set by an atexit hook, before daemon threads are ended: runs and writes in flight then stop at
// their next check (raising, so that nothing incomplete is committed) and give the hook, which
// waits for them (10 s at most), a clean end instead of a thread killed inside C++.
std::atomic<bool> g_exiting{false};
std::atomic<int> g_busy{0};  // WithoutGil sections in flight
std::atomic<bool> g_stopped{false};  // one of them was stopped for the exit
struct Busy {
  Busy() { ++g_busy; }
  ~Busy() { --g_busy; }
};

// Runs `work` with the GIL released. Python may shut down meanwhile, past the hook's wait:
// taking the GIL back then ends this thread inside gil_scoped_release's destructor (CPython calls
// pthread_exit there), which aborts the process. So the GIL is not taken back then, and the
// thread is ended here, outside any destructor; the forced unwind runs our destructors (a CSV's
// temporary file goes) and passes every catch of ours.
template <typename Work>
void WithoutGil(Work&& work) {
  Busy busy;  // until the GIL is back (released first): the exit hook must not go on before
  py::gil_scoped_release release;
  try {
    work();
  } catch (abi::__forced_unwind&) {
    if (Ending()) release.disarm();  // CPython is ending this thread: no Python after this
    throw;
  } catch (...) {
    if (Ending()) {
      release.disarm();
      pthread_exit(nullptr);
    }
    throw;
  }
  if (Ending()) {
    release.disarm();
    pthread_exit(nullptr);
  }
}

// A Python object that C++ may copy and drop without holding the GIL (kept, not dropped, once
// Python shuts down: taking the GIL then would end the thread inside a destructor).
using Shared = std::shared_ptr<py::object>;
Shared Share(py::object o) {
  return Shared(new py::object(std::move(o)), [](py::object* p) {
    if (Ending()) return;
    Gil gil;
    delete p;
  });
}

// The first Python exception of a run (its laws', or Ctrl-C), raised again when the run returns.
class PythonErrors {
 public:
  // keeps the current Python error (the GIL held); later ones are dropped
  void Keep(py::error_already_set&& error, std::string note = "") {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_) return;
    error_ = std::make_unique<py::error_already_set>(std::move(error));
    note_ = std::move(note);
  }
  // the interpreter is exiting: the run or write stops, and raises rather than completes
  void StopForExit() { exit_ = true; }
  bool any() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_ != nullptr || exit_;
  }
  [[noreturn]] void Raise(const std::string& when = "") {
    std::unique_ptr<py::error_already_set> error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      error = std::move(error_);
    }
    if (!error) throw std::runtime_error("stopped: the Python interpreter is exiting" + (when.empty() ? "" : " (" + when + ")"));
    // where it came from, as a note on the exception itself (Python 3.11)
    const std::string note = note_ + (note_.empty() || when.empty() ? "" : "; ") + when;
    if (!note.empty() && py::hasattr(error->value(), "add_note")) error->value().attr("add_note")(note);
    throw py::error_already_set(std::move(*error));
  }

 private:
  mutable std::mutex mutex_;
  std::unique_ptr<py::error_already_set> error_;
  std::string note_;
  std::atomic<bool> exit_{false};
};

// the run on this thread that Python laws made now report to
thread_local std::shared_ptr<PythonErrors> t_run_errors;

class RunScope {
 public:
  explicit RunScope(std::shared_ptr<PythonErrors> errors) : previous_(std::move(t_run_errors)) { t_run_errors = std::move(errors); }
  ~RunScope() { t_run_errors = std::move(previous_); }
  RunScope(const RunScope&) = delete;
  RunScope& operator=(const RunScope&) = delete;

 private:
  std::shared_ptr<PythonErrors> previous_;
};

// ---------------------------------------------------------------------------------------------
// Laws written in Python

// What a Python law's compute() gets.
struct Observation {
  double psi = 0, u = 0, v = 0, r = 0, cos_psi = 1, sin_psi = 0;
  py::array_t<double> relative_position, relative_velocity;  // (k, 2); relative_velocity (0, 2) for laws without
};

// What a Python law's constructor gets.
struct Context {
  int agent = 0;
  std::vector<int> neighbours;
  py::dict gains, hull;
  double boundary_layer = 0;
  LocalGradient gradient;
  py::array_t<double> gradient_matrix;
};

py::array_t<double> Pairs(const std::vector<Vec2>& vectors) {
  py::array_t<double> a({static_cast<py::ssize_t>(vectors.size()), py::ssize_t{2}});
  auto view = a.mutable_unchecked<2>();
  for (size_t i = 0; i < vectors.size(); ++i) {
    view(static_cast<py::ssize_t>(i), 0) = vectors[i].x();
    view(static_cast<py::ssize_t>(i), 1) = vectors[i].y();
  }
  return a;
}

py::dict HullDict(const HullParameters& h) {
  py::dict d;
  const std::pair<const char*, double> base[] = {{"m11", h.m11}, {"m22", h.m22}, {"m33", h.m33}, {"m23", h.m23},
                                                 {"d11", h.d11}, {"d22", h.d22}, {"d33", h.d33}, {"d23", h.d23},
                                                 {"l", h.l}};
  for (const auto& [name, value] : base) d[name] = value;
  for (size_t i = 0; i < HullParameters::kOptionalNames.size(); ++i) d[HullParameters::kOptionalNames[i]] = h.Optional(static_cast<int>(i));
  return d;
}

class PythonLaw final : public FollowerController {
 public:
  PythonLaw(std::string law, int agent, Shared instance, int state_size, bool relative_velocity,
            std::shared_ptr<PythonErrors> errors)
      : law_(std::move(law)), agent_(agent), instance_(std::move(instance)), state_size_(state_size),
        relative_velocity_(relative_velocity), errors_(std::move(errors)) {
    Gil gil;
    has_initial_ = py::hasattr(*instance_, "initial_state");
    has_gain_ = py::hasattr(*instance_, "switching_gain");
    compute_ = Share(instance_->attr("compute"));
  }

  int state_size() const override { return state_size_; }
  bool needs_relative_velocity() const override { return relative_velocity_; }

  void InitialState(const FollowerStart& start, double* state) const override {
    if (!has_initial_) return FollowerController::InitialState(start, state);
    Call("initial_state", [&] {
      py::dict s;
      s["theta0"] = Pairs({start.theta0}).attr("reshape")(2);
      s["upsilon0"] = Pairs({start.upsilon0}).attr("reshape")(2);
      s["eta0"] = Pairs({start.eta0}).attr("reshape")(2);
      Values(instance_->attr("initial_state")(s), "initial_state", state);
    });
  }

  ControlInput Compute(const FollowerObservation& obs, const double* state, double* state_derivative) const override {
    ControlInput input;
    Call("compute", [&] {
      Observation o;
      o.psi = obs.own.psi, o.u = obs.own.u, o.v = obs.own.v, o.r = obs.own.r;
      o.cos_psi = obs.own.cos_psi, o.sin_psi = obs.own.sin_psi;
      o.relative_position = Pairs(obs.relative_position);
      o.relative_velocity = Pairs(obs.relative_velocity);
      py::array_t<double> z(state_size_);
      std::copy(state, state + state_size_, z.mutable_data());
      const py::object out = (*compute_)(std::move(o), std::move(z));
      if (!py::isinstance<py::tuple>(out) || py::len(out) != 3) {
        throw std::runtime_error("compute() must return (F, T, state_derivative), got " + py::repr(out).cast<std::string>());
      }
      const py::tuple t = out;
      input.F = Real(t[0], "F");
      input.T = Real(t[1], "T");
      if (state_size_ > 0 || !t[2].is_none()) Values(t[2], "compute()'s state_derivative", state_derivative);
    });
    return input;
  }

  std::optional<double> SwitchingGain(const double* state) const override {
    if (!has_gain_) return std::nullopt;
    double gamma = 0;
    Call("switching_gain", [&] {
      py::array_t<double> z(state_size_);
      std::copy(state, state + state_size_, z.mutable_data());
      gamma = Real(instance_->attr("switching_gain")(std::move(z)), "switching_gain()");
    });
    return gamma;
  }

 private:
  // runs `body` with the GIL; a Python exception is kept for the run and becomes a C++ one
  template <typename Body>
  void Call(const char* what, Body&& body) const {
    Gil gil;
    try {
      body();
    } catch (py::error_already_set& e) {
      const std::string where = "raised in " + std::string(what) + "() of Python law '" + law_ + "' for agent " +
                                std::to_string(agent_);
      const std::string message = where + ": " + Short(e);
      errors_->Keep(std::move(e), where);
      throw std::runtime_error(message);
    } catch (const py::cast_error& e) {
      throw std::runtime_error("Python law '" + law_ + "' (agent " + std::to_string(agent_) + "): " + what +
                               "() returned a value of the wrong type: " + e.what());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("Python law '" + law_ + "' (agent " + std::to_string(agent_) + "): " + e.what());
    }
  }

  static double Real(py::handle x, const char* what) {
    try {
      return x.cast<double>();
    } catch (const py::cast_error&) {
      throw std::runtime_error(std::string(what) + " must be a number, got " + py::repr(x).cast<std::string>());
    }
  }

  void Values(py::handle x, const std::string& what, double* out) const {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(x);
    if (!a || a.ndim() != 1 || a.shape(0) != state_size_) {
      throw std::runtime_error(what + " must hold state_size = " + std::to_string(state_size_) + " numbers, got " +
                               py::repr(x).cast<std::string>());
    }
    std::copy(a.data(), a.data() + state_size_, out);
  }

  std::string law_;
  int agent_;
  Shared instance_, compute_;
  int state_size_;
  bool relative_velocity_;
  bool has_initial_ = false, has_gain_ = false;
  std::shared_ptr<PythonErrors> errors_;
};

void RegisterPythonLaw(const std::string& name, py::object factory, std::vector<std::string> gains,
                       std::optional<std::vector<double>> defaults, py::object check, const std::string& summary) {
  if (!PyCallable_Check(factory.ptr())) throw py::type_error("register_law: the factory must be callable (a class)");
  if (!check.is_none() && !PyCallable_Check(check.ptr())) throw py::type_error("register_law: check must be callable or None");
  LawDefinition law;
  law.name = name;
  law.gains = std::move(gains);
  law.summary = summary.empty() ? "a law written in Python" : summary;
  if (defaults) law.defaults = *defaults;
  const Shared make = Share(std::move(factory));
  if (!check.is_none()) {
    const Shared checker = Share(std::move(check));
    law.check = [checker, name](const LawGains& g) -> std::string {
      Gil gil;
      py::dict d;
      for (size_t i = 0; i < g.names().size(); ++i) d[py::str(g.names()[i])] = g.values()[i];
      try {
        const py::object problem = (*checker)(d);
        if (problem.is_none()) return "";
        if (!py::isinstance<py::str>(problem)) {
          return "its check returned " + py::repr(problem).cast<std::string>() + ", not None or a string";
        }
        return problem.cast<std::string>();
      } catch (py::error_already_set& e) {
        return "its check raised " + Short(e);
      }
    };
  }
  law.make = [make, name](const LawContext& c) -> std::unique_ptr<FollowerController> {
    std::shared_ptr<PythonErrors> errors = t_run_errors ? t_run_errors : std::make_shared<PythonErrors>();
    Gil gil;
    try {
      auto context = std::make_unique<Context>();
      context->agent = c.agent;
      context->neighbours = c.formation.NeighboursOf(c.agent);
      for (size_t i = 0; i < c.gains.names().size(); ++i) context->gains[py::str(c.gains.names()[i])] = c.gains.values()[i];
      context->hull = HullDict(c.hull);
      context->boundary_layer = c.sgn.boundary_layer;
      context->gradient = c.formation.LocalGradientOf(c.agent);
      const Eigen::MatrixXd G = context->gradient.Matrix(static_cast<int>(context->neighbours.size()));
      py::array_t<double> matrix({py::ssize_t{2}, static_cast<py::ssize_t>(G.cols())});
      for (Eigen::Index i = 0; i < 2; ++i) {
        for (Eigen::Index j = 0; j < G.cols(); ++j) matrix.mutable_at(i, j) = G(i, j);
      }
      context->gradient_matrix = matrix;
      py::object instance = (*make)(py::cast(std::move(context)));
      const int size = instance.attr("state_size").cast<int>();
      if (size < 0 || size > kMaxLawStateSize) {
        throw std::runtime_error("Python law '" + name + "' (agent " + std::to_string(c.agent) + "): state_size = " +
                                 std::to_string(size) + " is not in 0 ... " + std::to_string(kMaxLawStateSize));
      }
      const bool relative_velocity = instance.attr("needs_relative_velocity").cast<bool>();
      return std::make_unique<PythonLaw>(name, c.agent, Share(std::move(instance)), size, relative_velocity, errors);
    } catch (py::error_already_set& e) {
      const std::string where = "raised by the constructor of Python law '" + name + "' for agent " + std::to_string(c.agent);
      const std::string message = where + ": " + Short(e);
      errors->Keep(std::move(e), where);
      throw std::runtime_error(message);
    } catch (const py::cast_error& e) {
      throw std::runtime_error("Python law '" + name + "': state_size must be an int and needs_relative_velocity a bool (" +
                               e.what() + ")");
    }
  };
  RegisterLaw(std::move(law));
}

// ---------------------------------------------------------------------------------------------
// Scenes, runs and results

struct PyScene {
  std::shared_ptr<const Scene> scene;
  RunSettings settings;
};

const char* EngineName(RunSettings::Engine e) { return e == RunSettings::Engine::kSingleModel ? "single" : "vessels"; }

// every setting the run uses, checked as `flotilla run` checks its options
// a refusal of the settings as Python raises it: a ValueError that starts with the scene's path
py::value_error SettingsError(const Scene& scene, const std::exception& e) {
  const std::string message = e.what();
  return py::value_error(message.rfind(scene.path(), 0) == 0 ? message : scene.path() + ": " + message);
}

void Validate(const Scene& scene, const RunSettings& s) {
  try {
    CheckRunSettings(scene, s);
  } catch (const std::exception& e) {
    throw SettingsError(scene, e);
  }
}

// A Python value as a setting's value: its kind as Python has it, for the schema to check
// (bool is an int to Python: a number setting must not take True, nor an int setting 1.5)
SettingValue FromPython(const std::string& key, py::handle value) {
  const std::string given = py::repr(value).cast<std::string>();
  if (value.is_none()) return SettingValue::None();
  if (py::isinstance<py::bool_>(value)) return SettingValue::Bool(value.cast<bool>(), given);
  if (py::isinstance<py::int_>(value)) {
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
    SettingValue v = SettingValue::Integer(overflow ? 0 : x, given);
    if (overflow) {
      v.out_of_range = true;
      v.number = PyLong_AsDouble(value.ptr());  // beyond a double's range (10**400): inf, refused by number settings
      if (v.number == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        v.number = std::numeric_limits<double>::infinity();
      }
    }
    return v;
  }
  if (py::isinstance<py::float_>(value)) return SettingValue::Number(value.cast<double>(), given);
  if (py::isinstance<py::str>(value)) return SettingValue::Text(value.cast<std::string>(), given);
  SettingValue v;
  v.kind = SettingValue::Kind::kOther;
  v.given = given;
  if (py::isinstance<py::dict>(value) && key == "gains") {
    v.kind = SettingValue::Kind::kGains;
    for (const auto& [name, x] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(name)) {
        throw py::type_error("setting 'gains' must be a dict keyed by gain names, got " + py::repr(name).cast<std::string>());
      }
      const std::string gain = name.cast<std::string>();
      const SettingValue number = FromPython("gains['" + gain + "']", x);
      if (number.kind != SettingValue::Kind::kNumber && number.kind != SettingValue::Kind::kInteger) {
        throw py::type_error("setting 'gains['" + gain + "']' must be a number, got " + number.given);
      }
      if (!std::isfinite(number.number)) throw py::value_error("setting 'gains['" + gain + "']' is out of a double's range");
      v.gains.emplace_back(gain, number.number);
    }
  }
  return v;
}

py::object ToPythonValue(const SettingValue& v) {
  switch (v.kind) {
    case SettingValue::Kind::kNumber: return py::float_(v.number);
    case SettingValue::Kind::kInteger: return py::int_(v.integer);
    case SettingValue::Kind::kBool: return py::bool_(v.truth);
    case SettingValue::Kind::kText: return py::str(v.text);
    case SettingValue::Kind::kGains: {
      py::dict d;
      for (const auto& [name, x] : v.gains) d[py::str(name)] = x;
      return std::move(d);
    }
    default: return py::none();
  }
}

// the schema's errors as Python's: a wrong kind is a TypeError, a wrong value a ValueError
void Set(const Scene& scene, RunSettings* s, const std::string& key, py::handle value) {
  try {
    SetRunSetting(scene, s, key, FromPython(key, value));
  } catch (const SettingTypeError& e) {
    throw py::type_error(e.what());
  } catch (const SettingValueError& e) {
    throw py::value_error(e.what());
  }
}

RunSettings WithOverrides(const PyScene& s, const py::kwargs& overrides) {
  RunSettings settings = s.settings;
  if (overrides.contains("law")) Set(*s.scene, &settings, "law", overrides["law"]);  // first: it drops gains
  for (const auto& [key, value] : overrides) {
    const std::string name = key.cast<std::string>();
    if (name == "law") continue;
    if (name != "gains") {
      Set(*s.scene, &settings, name, value);
      continue;
    }
    std::vector<std::pair<std::string, double>> earlier = settings.gains;
    Set(*s.scene, &settings, name, value);
    for (const auto& gain : earlier) {
      const bool replaced = std::any_of(settings.gains.begin(), settings.gains.end(),
                                        [&](const auto& g) { return g.first == gain.first; });
      if (!replaced) settings.gains.push_back(gain);
    }
  }
  Validate(*s.scene, settings);
  return settings;
}

py::dict SettingsDict(const Scene& scene, const RunSettings& s) {
  py::dict d;
  for (const auto& [name, v] : RunSettingValues(scene, s)) d[py::str(name)] = ToPythonValue(v);
  return d;
}

// Every sample of a run, as the CSV has them.
class Recorder final : public SampleSink {
 public:
  void Write(double t, const std::vector<AgentSample>& samples) override { WriteWithSeparation(t, samples, {}); }
  void WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) override {
    times.push_back(t);
    this->samples.push_back(samples);
    separations.push_back(separation);
  }
  std::vector<double> times;
  std::vector<std::vector<AgentSample>> samples;
  std::vector<FleetSeparation> separations;
};

// A run's whole state at its end (or at a stop): what `Scene.run(resume=...)` goes on from, and
// what State.save writes as a checkpoint file (checkpoint.h).
struct PyState {
  std::shared_ptr<const Checkpoint> checkpoint;
  std::string source = "the state";  // for messages: the file it was loaded from, if it was
};

struct PyResult {
  std::shared_ptr<const Scene> scene;
  RunSettings settings;
  RunResult result;
  std::shared_ptr<Recorder> record;
  PyState state;

  py::ssize_t rows() const { return static_cast<py::ssize_t>(record->times.size()); }
  py::ssize_t agents() const { return static_cast<py::ssize_t>(scene->agents().size()); }
  // (samples, agents) of one number per agent sample
  template <typename Get>
  py::array_t<double> PerAgent(Get get) const {
    py::array_t<double> a({rows(), agents()});
    auto view = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < rows(); ++i) {
      for (py::ssize_t j = 0; j < agents(); ++j) view(i, j) = get(record->samples[static_cast<size_t>(i)][static_cast<size_t>(j)]);
    }
    return a;
  }
  // (samples, agents, 2)
  template <typename Get>
  py::array_t<double> PerAgent2(Get get) const {
    py::array_t<double> a({rows(), agents(), py::ssize_t{2}});
    auto view = a.mutable_unchecked<3>();
    for (py::ssize_t i = 0; i < rows(); ++i) {
      for (py::ssize_t j = 0; j < agents(); ++j) {
        const Vec2 v = get(record->samples[static_cast<size_t>(i)][static_cast<size_t>(j)]);
        view(i, j, 0) = v.x();
        view(i, j, 1) = v.y();
      }
    }
    return a;
  }
};

// Whether Ctrl-C (or another signal handler's exception) asks C++ to stop: takes the GIL. A
// Python shutting down stops the run too (WithoutGil then ends the thread).
bool Interrupted(PythonErrors& errors) {
  if ((g_exiting && gettid() != getpid()) || Ending()) {  // the main thread's own work goes on
    g_stopped = true;
    errors.StopForExit();
    return true;
  }
  Gil gil;
  if (PyErr_CheckSignals() == 0) return false;
  errors.Keep(py::error_already_set());
  return true;
}

// The samples a run keeps, and a refusal when they would not fit in half the machine's memory.
void CheckRecordFits(const Scene& scene, const RunSettings& settings) {
  const double rows = std::floor(static_cast<double>(StepCount(settings)) / static_cast<double>(SampleEvery(settings))) + 2;
  const double bytes = rows * static_cast<double>(scene.agents().size()) * (sizeof(AgentSample) + 16);
  const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  if (memory > 0 && bytes > memory / 2) {
    char text[256];
    std::snprintf(text, sizeof(text), "%.0f samples of %zu agents would take %.3g GB to keep, more than half of this "
                  "machine's %.3g GB: raise sample_period or shorten duration", rows, scene.agents().size(), bytes / 1e9,
                  memory / 1e9);
    throw py::value_error(scene.path() + ": " + text);
  }
}

// Runs with the GIL released; Ctrl-C (checked at every sample) ends the run. From `resume`'s
// state when given; `end` gets the state the run ended in.
RunResult RunReleased(const PyScene& s, const RunSettings& settings, SampleSink* sink, const Checkpoint* resume = nullptr,
                      const std::string& resume_name = "", Checkpoint* end = nullptr) {
  auto errors = std::make_shared<PythonErrors>();
  std::atomic<int> stop{0};
  RunResult result;
  try {
    WithoutGil([&] {
      RunScope scope(errors);
      RunSession session(*s.scene, settings, resume, resume_name);
      RunOptions options;
      options.stop = &stop;
      options.after_sample = [&](const Simulation&) {
        if (Interrupted(*errors)) stop.store(SIGINT);
      };
      if (end) {
        // only at a stop and at the end
        options.checkpoint_every = std::numeric_limits<double>::infinity();
        session.SetCheckpoints(*end, [end](Checkpoint& state) {
          end->simulation = std::move(state.simulation);
          end->runner = state.runner;
        });
      }
      result = session.Execute(sink, options);
    });
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::exception&) {
    if (errors->any()) errors->Raise();  // the Python law's own exception
    throw;
  }
  if (errors->any()) {
    char when[64];
    std::snprintf(when, sizeof(when), "the run stopped at t = %g s", result.end_time);
    errors->Raise(when);
  }
  if (result.status == RunResult::Status::kFailed) throw std::runtime_error(s.scene->path() + ": " + result.message);
  return result;
}

PyResult RunScene(const PyScene& s, const py::kwargs& given) {
  PyResult r;
  r.scene = s.scene;
  py::kwargs overrides = given;
  std::shared_ptr<const Checkpoint> resume;
  std::string resume_name;
  if (overrides.contains("resume")) {
    const py::object from = overrides["resume"];
    PyDict_DelItemString(overrides.ptr(), "resume");
    if (!py::isinstance<PyState>(from)) throw py::type_error("resume: a flotilla.State (Result.state or State.load), not " + std::string(py::str(from.get_type())));
    const PyState& state = from.cast<const PyState&>();
    resume = state.checkpoint;
    resume_name = "resume: " + state.source;
    CheckCheckpointFits(*resume, *s.scene, resume_name);  // which scene first, then what is asked of it
    for (const auto& [key, value] : overrides) {
      if (key.cast<std::string>() != "duration") {
        throw py::value_error("resume: the run goes on with its own settings; only duration (to extend it) may be given, not " +
                              key.cast<std::string>());
      }
    }
    std::optional<double> duration;
    if (overrides.contains("duration")) duration = overrides["duration"].cast<double>();
    try {
      r.settings = ResumedSettings(*resume, *s.scene, resume_name, duration, "resume: duration");
    } catch (const CheckpointError&) {
      throw;
    } catch (const std::exception& e) {  // the settings' refusals, as Scene.run gives them
      throw SettingsError(*s.scene, e);
    }
  } else {
    r.settings = WithOverrides(s, overrides);
  }
  CheckRecordFits(*s.scene, r.settings);
  r.record = std::make_shared<Recorder>();
  auto end = std::make_shared<Checkpoint>(CheckpointHeader(*s.scene, s.scene->path(), r.settings, std::max(1.0, r.settings.timestep), false));
  r.result = RunReleased(s, r.settings, r.record.get(), resume.get(), resume_name, end.get());
  if (!end->simulation.engine.empty()) r.state.checkpoint = end;  // none after a divergence
  return r;
}

py::object CompareScene(const PyScene& s, double tolerance, const py::kwargs& overrides) {
  if (!(tolerance > 0)) throw py::value_error("tolerance must be > 0");
  const RunSettings settings = WithOverrides(s, overrides);
  auto errors = std::make_shared<PythonErrors>();
  nlohmann::json j;
  try {
    WithoutGil([&] {
      RunScope scope(errors);
      j = CompareJson(*s.scene, settings, tolerance, [&errors] { return Interrupted(*errors); });
    });
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::exception&) {
    if (errors->any()) errors->Raise();
    throw;
  }
  return ToPython(j);
}

// Feeds every sample to `sink` with the GIL released, stopping for Ctrl-C (then nothing is kept).
void Replay(const PyResult& r, SampleSink* sink) {
  PythonErrors errors;
  WithoutGil([&] {
    for (size_t i = 0; i < r.record->times.size(); ++i) {
      if (i % 100 == 0 && Interrupted(errors)) break;
      sink->WriteWithSeparation(r.record->times[i], r.record->samples[i], r.record->separations[i]);
    }
  });
  if (errors.any()) errors.Raise();
}

// A path as the OS will see it: one with a NUL would be cut there (Python's open() refuses it too).
const std::string& CheckedPath(const std::string& path, const char* what) {
  if (path.find('\0') != std::string::npos) throw py::value_error(std::string(what) + ": the path holds a NUL character");
  if (path.empty()) throw py::value_error(std::string(what) + ": the path is empty");
  return path;
}

// summary.json as `flotilla run` writes it, describing the CSV that to_csv writes (its size and FNV-1a)
nlohmann::json ResultSummary(const PyResult& r) {
  nlohmann::json j = SummaryJson(*r.scene, r.settings, r.result);
  CsvDigest csv(*r.scene);
  Replay(r, &csv);
  j["trajectory"] = TrajectoryFileJson(csv.bytes(), csv.fnv1a64());
  return j;
}

void ToCsv(const PyResult& r, const std::string& path_given) {
  const std::string& path = CheckedPath(path_given, "to_csv");
  CsvTrajectoryWriter csv(path, *r.scene);
  Replay(r, &csv);
  WithoutGil([&] {
    csv.Close();
    csv.Commit();
  });
}

void WriteVideo(const PyResult& r, const std::string& path_given, int width, int height, int fps, const std::string& encoder,
                const std::string& preset) {
  const std::string& path = CheckedPath(path_given, "write_video");
  VideoSettings settings;
  settings.width = width;
  settings.height = height;
  settings.fps = fps;
  settings.encoder = encoder;
  settings.preset = preset;
  CheckVideoSettings(settings);
  VideoSink video(*r.scene, path, settings, r.settings.law, r.result.end_time);
  Replay(r, &video);
  WithoutGil([&] {
    video.Finish();
    video.Commit();
  });
}

}  // namespace
}  // namespace flotilla::python

PYBIND11_MODULE(_flotilla, m) {
  using namespace flotilla;
  using namespace flotilla::python;
  InstallMujocoErrorHandlers();
  UseRenderer(LinkedRenderer());  // linked in: the render module would need symbols Python does not export
  // at exit, before daemon threads are ended: let runs and writes in flight stop cleanly
  py::module_::import("atexit").attr("register")(py::cpp_function([] {
    g_exiting = true;
    py::gil_scoped_release release;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (g_busy.load() > 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    // and a moment for the stopped threads' own handlers of the exception they now raise
    if (g_stopped) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }));
  m.doc() = "Flotilla: angle-based formation tracking of underactuated surface vessels on MuJoCo";
  m.attr("__version__") = FLOTILLA_VERSION;
  m.attr("law_api_version") = FLOTILLA_LAW_API_VERSION;

  py::class_<Observation>(m, "Observation", "what a follower measures: own state, neighbours' relative hand points")
      .def_readonly("psi", &Observation::psi)
      .def_readonly("u", &Observation::u)
      .def_readonly("v", &Observation::v)
      .def_readonly("r", &Observation::r)
      .def_readonly("cos_psi", &Observation::cos_psi)
      .def_readonly("sin_psi", &Observation::sin_psi)
      .def_readonly("relative_position", &Observation::relative_position, "(k, 2): h_j - h_i per neighbour")
      .def_readonly("relative_velocity", &Observation::relative_velocity, "(k, 2), or (0, 2) without needs_relative_velocity");

  py::class_<Context>(m, "LawContext", "what a law's constructor gets for one follower")
      .def_readonly("agent", &Context::agent)
      .def_readonly("neighbours", &Context::neighbours, "agent indices, in the order of the observation's rows")
      .def_readonly("gains", &Context::gains)
      .def_readonly("hull", &Context::hull, "the hull the controller assumes, by parameter name")
      .def_readonly("boundary_layer", &Context::boundary_layer, "0: sgn, else sat(x / boundary_layer)")
      .def_readonly("gradient_matrix", &Context::gradient_matrix, "G (2 x 2k): F_i(x) = G @ x.ravel()")
      .def("gradient", [](const Context& c, py::array_t<double, py::array::c_style | py::array::forcecast> x) {
             if (x.ndim() != 2 || x.shape(1) != 2 || x.shape(0) != static_cast<py::ssize_t>(c.neighbours.size())) {
               throw py::value_error("gradient: needs a (" + std::to_string(c.neighbours.size()) + ", 2) array");
             }
             std::vector<Vec2> relative;
             for (py::ssize_t i = 0; i < x.shape(0); ++i) relative.emplace_back(x.at(i, 0), x.at(i, 1));
             const Vec2 g = c.gradient(relative);
             py::array_t<double> out(2);
             out.mutable_at(0) = g.x();
             out.mutable_at(1) = g.y();
             return out;
           },
           "F_i(x): the angle potential's gradient on relative vectors (k, 2)");

  m.def("register_law", &RegisterPythonLaw, py::arg("name"), py::arg("factory"), py::arg("gains") = std::vector<std::string>{},
        py::arg("defaults") = py::none(), py::arg("check") = py::none(), py::arg("summary") = "",
        "Registers a law written in Python under `name`; see flotilla.Law for the contract.");
  m.def("load_law_library", [](const std::string& path) { return LoadLawLibrary(CheckedPath(path, "load_law_library")); },
        py::arg("path"), "Loads a C++ law library (law_api.h); returns its laws' names.");
  m.def("law_names", &LawNames);
  m.def("law_info", [](const std::string& name) {
    const LawDefinition* law = FindLaw(name);
    if (!law) throw py::key_error("no law '" + name + "'");
    py::dict d;
    d["name"] = law->name;
    d["gains"] = law->gains;
    d["defaults"] = law->defaults;
    d["summary"] = law->summary;
    d["adapts_gamma"] = law->adapts_gamma;
    d["family"] = law->family;
    d["measures"] = law->measures;
    d["frame"] = ToString(law->frame);
    d["invariant_to"] = law->invariant_to;
    std::vector<std::string> agents;
    if (law->drives_vessels) agents.push_back("vessel");
    if (law->drives_points) agents.push_back("point");
    d["agents"] = agents;
    return d;
  });

  py::class_<PyScene> scene_class(m, "Scene", "a scene file, loaded and validated once, with its run settings");
  scene_class.def_static("load", [](const std::string& path_given, bool allow_scene_libraries) {
            const std::string& path = CheckedPath(path_given, "Scene.load");
            std::shared_ptr<const Scene> scene;
            WithoutGil([&] {
              LoadOptions options;
              options.allow_scene_libraries = allow_scene_libraries;
              scene = std::make_shared<const Scene>(Scene::Load(path, {}, options));
            });
            return PyScene{scene, RunSettings::FromScene(*scene)};
          }, py::arg("path"), py::kw_only(), py::arg("allow_scene_libraries") = false,
          "Loads and validates a scene. The law libraries it names (flotilla/law_library) are native code: loaded "
          "only with allow_scene_libraries=True, or when load_law_library loaded them first.")
      .def_property_readonly("path", [](const PyScene& s) { return s.scene->path(); })
      .def_property_readonly("agents", [](const PyScene& s) {
        std::vector<std::string> names;
        for (const Agent& a : s.scene->agents()) names.push_back(a.name);
        return names;
      })
      .def_property_readonly("roles", [](const PyScene& s) {
        std::vector<std::string> roles;
        for (const Agent& a : s.scene->agents()) roles.push_back(ToString(a.role));
        return roles;
      })
      .def_property_readonly("settings", [](const PyScene& s) { return SettingsDict(*s.scene, s.settings); })
      .def("set", [](PyScene& s, const py::kwargs& settings) { s.settings = WithOverrides(s, settings); },
           "changes settings by name (law, gains, gamma, duration, dt, sample_period, boundary_layer, disturbances, "
           "seed, euler, threads, engine)")
      .def("check", [](const PyScene& s) {
            nlohmann::json report;
            auto errors = std::make_shared<PythonErrors>();
            try {
              WithoutGil([&] {
                RunScope scope(errors);
                const double checked = CheckFirstStep(*s.scene);
                report = CheckReport(*s.scene, checked);
              });
            } catch (const py::error_already_set&) {
              throw;
            } catch (const std::exception&) {
              if (errors->any()) errors->Raise();
              throw;
            }
            return ToPython(report);
          }, "what `flotilla check --json` prints, as a dict")
      .def("run", &RunScene, "runs the scene with its settings and these overrides; returns a Result. "
           "resume=STATE (a Result's state, or State.load(path)) goes on from it, with its settings (duration= extends it): "
           "the same samples and summary as a run never stopped; the Result then holds the samples from there on")
      .def("__repr__", [](const PyScene& s) { return "<flotilla.Scene '" + s.scene->path() + "', law " + s.settings.law + ">"; });

  // the settings as attributes too: set one and it is checked at once
  for (const SettingSpec& spec : RunSettingSchema()) {
    const std::string key = spec.name;
    scene_class.def_property(
        spec.name.c_str(), [key](const PyScene& s) { return py::object(SettingsDict(*s.scene, s.settings)[py::str(key)]); },
        [key](PyScene& s, py::object value) {
          RunSettings next = s.settings;
          Set(*s.scene, &next, key, value);
          Validate(*s.scene, next);
          s.settings = next;
        });
  }

  m.def("settings", [] {
    py::list out;
    for (const SettingSpec& spec : RunSettingSchema()) {
      py::dict d;
      d["name"] = spec.name;
      d["option"] = spec.option;
      d["type"] = TypeName(spec.type);
      d["unit"] = spec.unit;
      d["range"] = spec.range;
      d["choices"] = spec.choices;
      d["default"] = spec.default_value;
      d["doc"] = spec.doc;
      d["depends"] = spec.depends;
      d["study"] = spec.study;
      out.append(d);
    }
    return out;
  }, "every run setting, as `flotilla settings --json` lists them: a list of dicts");

  m.def("compare", &CompareScene, py::arg("scene"), py::arg("tolerance") = 1e-4,
        "MuJoCo against the analytic model, as `flotilla compare --json`: a dict");

  py::class_<PyState>(m, "State", "a run's whole state where it ended: Scene.run(resume=state) goes on from it")
      .def_property_readonly("time", [](const PyState& s) {
        return static_cast<double>(s.checkpoint->runner.step) * CheckpointTimestep(*s.checkpoint);
      })
      .def("save", [](const PyState& s, const std::string& path) {
        WriteFileAtomically(CheckedPath(path, "State.save"), SerializeCheckpoint(*s.checkpoint));
      }, py::arg("path"), "writes it as a checkpoint file (the format of `flotilla run`'s checkpoint.bin)")
      .def_static("load", [](const std::string& path) {
        PyState s;
        s.checkpoint = std::make_shared<const Checkpoint>(ReadCheckpointFile(CheckedPath(path, "State.load")));
        s.source = path;
        return s;
      }, py::arg("path"), "reads a checkpoint file (State.save's, or a run directory's checkpoint.bin)")
      .def("__repr__", [](const PyState& s) {
        return "<flotilla.State of '" + s.checkpoint->scene_path + "' at t = " +
               std::to_string(static_cast<double>(s.checkpoint->runner.step) * CheckpointTimestep(*s.checkpoint)) + " s>";
      });

  py::class_<PyResult>(m, "Result", "a finished run: numpy arrays by sample (rows) and agent (columns)")
      .def_property_readonly("state", [](const PyResult& r) { return r.state.checkpoint ? py::cast(r.state) : py::none(); },
                             "the run's whole state where it ended (None after a divergence): "
                             "Scene.run(resume=result.state) goes on from it")
      .def_property_readonly("status", [](const PyResult& r) { return ToString(r.result.status); })
      .def_property_readonly("message", [](const PyResult& r) { return r.result.message; })
      .def_property_readonly("end_time", [](const PyResult& r) { return r.result.end_time; })
      .def_property_readonly("agents", [](const PyResult& r) {
        std::vector<std::string> names;
        for (const Agent& a : r.scene->agents()) names.push_back(a.name);
        return names;
      })
      .def_property_readonly("t", [](const PyResult& r) { return py::array_t<double>(r.rows(), r.record->times.data()); })
      .def_property_readonly("x", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.motion.x; }); })
      .def_property_readonly("y", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.motion.y; }); })
      .def_property_readonly("psi", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.motion.psi; }); })
      .def_property_readonly("u", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.motion.u; }); })
      .def_property_readonly("v", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.motion.v; }); })
      .def_property_readonly("r", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.motion.r; }); })
      .def_property_readonly("h", [](const PyResult& r) { return r.PerAgent2([](const AgentSample& s) { return s.motion.hand_point; }); })
      .def_property_readonly("h_desired", [](const PyResult& r) { return r.PerAgent2([](const AgentSample& s) { return s.desired; }); })
      .def_property_readonly("error", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.error; }); })
      .def_property_readonly("F", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.input.F; }); })
      .def_property_readonly("T", [](const PyResult& r) { return r.PerAgent([](const AgentSample& s) { return s.input.T; }); })
      .def_property_readonly("gamma", [](const PyResult& r) {
        return r.PerAgent([](const AgentSample& s) { return s.gamma.value_or(std::numeric_limits<double>::quiet_NaN()); });
      })
      .def_property_readonly("separation", [](const PyResult& r) {
            std::vector<double> d;
            for (const FleetSeparation& s : r.record->separations) d.push_back(s.vessels);
            return py::array_t<double>(r.rows(), d.data());
          }, "per sample: the least separation of two vessels' footprints, m (< 0: their deepest overlap)")
      .def_property_readonly("clearance", [](const PyResult& r) {
            std::vector<double> d;
            for (const FleetSeparation& s : r.record->separations) d.push_back(s.obstacles);
            return py::array_t<double>(r.rows(), d.data());
          }, "per sample: the least separation of a vessel's footprint from an obstacle, m (NaN without obstacles)")
      .def_property_readonly("summary", [](const PyResult& r) { return ToPython(SummaryJson(*r.scene, r.settings, r.result)); },
                             "what summary.json holds, as a dict, but for 'trajectory' (the CSV file it describes: "
                             "write_summary adds that of the file to_csv writes)")
      .def("to_csv", &ToCsv, py::arg("path"), "writes trajectory.csv as `flotilla run` does")
      .def("write_summary", [](const PyResult& r, const std::string& path_given) {
        const std::string& path = CheckedPath(path_given, "write_summary");
            OutputFile file(path);
            file.Write(ResultSummary(r).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
            file.Close();
            file.Commit();
          }, py::arg("path"), "writes summary.json as `flotilla run` does")
      .def("write_video", &WriteVideo, py::arg("path"), py::arg("width") = 1280, py::arg("height") = 720, py::arg("fps") = 30,
           py::arg("encoder") = "libx264", py::arg("preset") = "veryfast", "renders the run into an MP4 as `flotilla run --video` does");
}
