// jsbsim_shim.cpp: the extern "C" shim of jsbsim-sys around JSBSim::FGFDMExec.
// See jsbsim_shim.h for the conventions (status codes, errors, locking, log).

#include "jsbsim_shim.h"

#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "FGFDMExec.h"
#include "FGJSBBase.h"
#include "initialization/FGInitialCondition.h"
#include "input_output/FGLog.h"
#include "input_output/FGPropertyManager.h"
#include "simgear/misc/sg_path.hxx"
#include "simgear/props/props.hxx"

namespace {

// Process-wide lock around JSBSim's model loading, initial conditions and
// destruction, which touch shared static state.
std::mutex g_load_mutex;

std::atomic<jsb_log_fn> g_log_callback{nullptr};

// The last error of this thread, returned by jsb_last_error().
thread_local std::string t_last_error;

// The error-level log messages seen on this thread since the current shim
// call began: JSBSim often reports why a load failed only through its log.
thread_local std::string t_logged_errors;

// Forwards JSBSim's log records of this thread to the process-wide callback.
class ShimLogger : public JSBSim::FGLogger {
 public:
  void SetLevel(JSBSim::LogLevel level) override {
    log_level = level;
    buffer_.clear();
  }
  void FileLocation(const std::string& filename, int line) override {
    buffer_ += filename;
    buffer_ += ":";
    buffer_ += std::to_string(line);
    buffer_ += ": ";
  }
  void Message(const std::string& message) override { buffer_ += message; }
  void Flush() override {
    // Trim the blank lines JSBSim wraps its messages in.
    size_t begin = buffer_.find_first_not_of(" \t\r\n");
    if (begin == std::string::npos) {
      buffer_.clear();
      return;
    }
    size_t end = buffer_.find_last_not_of(" \t\r\n");
    std::string text = buffer_.substr(begin, end - begin + 1);
    buffer_.clear();
    int level = static_cast<int>(log_level);
    if (level >= JSB_LOG_ERROR && level <= JSB_LOG_FATAL) {
      if (!t_logged_errors.empty()) t_logged_errors += "; ";
      t_logged_errors += text;
    }
    jsb_log_fn cb = g_log_callback.load(std::memory_order_acquire);
    if (cb != nullptr) cb(level, text.c_str());
  }

 private:
  std::string buffer_;
};

thread_local bool t_logger_installed = false;

// Called at the start of every entry point that may reach JSBSim.
void enter() {
  if (!t_logger_installed) {
    JSBSim::SetLogger(std::make_shared<ShimLogger>());
    t_logger_installed = true;
  }
  t_logged_errors.clear();
}

int fail(std::string message) {
  if (!t_logged_errors.empty()) {
    message += " (JSBSim: ";
    message += t_logged_errors;
    message += ")";
  }
  t_last_error = std::move(message);
  return JSB_ERROR;
}

// Runs f, turning every C++ exception into an error status with its text.
template <typename F>
int guarded(const char* what, F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    return fail(std::string(what) + ": " + e.what());
  } catch (const std::string& s) {
    return fail(std::string(what) + ": " + s);
  } catch (const char* s) {
    return fail(std::string(what) + ": " + (s ? s : "(null)"));
  } catch (...) {
    return fail(std::string(what) + ": unknown C++ exception");
  }
}

SGPath path_of(const char* utf8) { return SGPath::fromUtf8(std::string(utf8)); }

}  // namespace

struct jsb_fdm {
  std::unique_ptr<JSBSim::FGFDMExec> exec;
  bool outputs_enabled = false;
};

namespace {

// With file outputs off, retarget every declared output to JSBSim's console
// sink (which lands in our logger, not in a file) and disable it, before the
// initial conditions open the files.
void silence_outputs(jsb_fdm* fdm) {
  if (fdm->outputs_enabled) return;
  JSBSim::FGFDMExec& exec = *fdm->exec;
  for (int n = 0; !exec.GetOutputFileName(n).empty(); ++n) {
    exec.SetOutputFileName(n, "COUT");
  }
  exec.DisableOutput();
  auto pm = exec.GetPropertyManager();
  for (int n = 0; n < 64; ++n) {
    std::string name = "simulation/output[" + std::to_string(n) + "]/enabled";
    if (n == 0 && !pm->HasNode(name)) name = "simulation/output/enabled";
    SGPropertyNode* node = pm->GetNode(name, false);
    if (node == nullptr) {
      if (n > 0) break;
      continue;
    }
    node->setBoolValue(false);
  }
}

}  // namespace

extern "C" {

const char* jsb_version(void) { return JSBSIM_VERSION; }

const char* jsb_last_error(void) { return t_last_error.c_str(); }

void jsb_set_log_callback(jsb_log_fn callback) {
  g_log_callback.store(callback, std::memory_order_release);
}

int jsb_fdm_new(const char* root_dir, const char* output_dir, jsb_fdm** out) {
  enter();
  if (out == nullptr || root_dir == nullptr) return fail("jsb_fdm_new: null argument");
  *out = nullptr;
  return guarded("creating the JSBSim instance", [&]() {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    auto fdm = std::make_unique<jsb_fdm>();
    fdm->exec = std::make_unique<JSBSim::FGFDMExec>();
    JSBSim::FGFDMExec& exec = *fdm->exec;
    exec.SetRootDir(path_of(root_dir));
    exec.SetAircraftPath(SGPath("aircraft"));
    exec.SetEnginePath(SGPath("engine"));
    exec.SetSystemsPath(SGPath("systems"));
    if (output_dir != nullptr) {
      fdm->outputs_enabled = true;
      exec.SetOutputPath(path_of(output_dir));
    }
    *out = fdm.release();
    return JSB_OK;
  });
}

void jsb_fdm_free(jsb_fdm* fdm) {
  if (fdm == nullptr) return;
  enter();
  guarded("destroying the JSBSim instance", [&]() {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    delete fdm;
    return JSB_OK;
  });
}

int jsb_fdm_load_script(jsb_fdm* fdm, const char* script_path, double dt,
                        const char* ic_path) {
  enter();
  if (fdm == nullptr || script_path == nullptr) return fail("jsb_fdm_load_script: null argument");
  std::string what = std::string("loading script ") + script_path;
  return guarded(what.c_str(), [&]() {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    JSBSim::FGFDMExec& exec = *fdm->exec;
    SGPath ic = ic_path != nullptr ? path_of(ic_path) : SGPath();
    if (!exec.LoadScript(path_of(script_path), dt, ic)) {
      return fail(what + ": JSBSim could not load it");
    }
    silence_outputs(fdm);
    if (!exec.RunIC()) return fail(what + ": the initial conditions failed");
    return JSB_OK;
  });
}

int jsb_fdm_load_model(jsb_fdm* fdm, const char* model, const char* ic_path, double dt) {
  enter();
  if (fdm == nullptr || model == nullptr || ic_path == nullptr) {
    return fail("jsb_fdm_load_model: null argument");
  }
  if (!(dt > 0.0)) return fail("jsb_fdm_load_model: dt must be > 0 s");
  std::string what = std::string("loading aircraft ") + model;
  return guarded(what.c_str(), [&]() {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    JSBSim::FGFDMExec& exec = *fdm->exec;
    if (!exec.LoadModel(std::string(model))) {
      return fail(what + ": JSBSim could not load it");
    }
    if (!exec.GetIC()->Load(path_of(ic_path), false)) {
      return fail(std::string("loading initial conditions ") + ic_path +
                  ": JSBSim could not load them");
    }
    exec.Setdt(dt);
    silence_outputs(fdm);
    if (!exec.RunIC()) return fail(what + ": the initial conditions failed");
    return JSB_OK;
  });
}

int jsb_fdm_reset(jsb_fdm* fdm) {
  enter();
  if (fdm == nullptr) return fail("jsb_fdm_reset: null argument");
  return guarded("resetting to the initial conditions", [&]() {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    JSBSim::FGFDMExec& exec = *fdm->exec;
    exec.ResetToInitialConditions(JSBSim::FGFDMExec::DONT_EXECUTE_RUN_IC);
    silence_outputs(fdm);
    if (!exec.RunIC()) return fail("resetting: the initial conditions failed");
    return JSB_OK;
  });
}

int jsb_fdm_run(jsb_fdm* fdm, int* running) {
  enter();
  if (fdm == nullptr || running == nullptr) return fail("jsb_fdm_run: null argument");
  return guarded("stepping JSBSim", [&]() {
    *running = fdm->exec->Run() ? 1 : 0;
    return JSB_OK;
  });
}

double jsb_fdm_sim_time(const jsb_fdm* fdm) { return fdm->exec->GetSimTime(); }

double jsb_fdm_dt(const jsb_fdm* fdm) { return fdm->exec->GetDeltaT(); }

int jsb_fdm_has_property(const jsb_fdm* fdm, const char* name) {
  if (fdm == nullptr || name == nullptr) return 0;
  enter();
  try {
    return fdm->exec->GetPropertyManager()->HasNode(std::string(name)) ? 1 : 0;
  } catch (...) {
    return 0;
  }
}

int jsb_fdm_property(jsb_fdm* fdm, const char* name, jsb_prop** out) {
  enter();
  if (fdm == nullptr || name == nullptr || out == nullptr) {
    return fail("jsb_fdm_property: null argument");
  }
  *out = nullptr;
  std::string what = std::string("property ") + name;
  return guarded(what.c_str(), [&]() {
    SGPropertyNode* node = fdm->exec->GetPropertyManager()->GetNode(std::string(name), false);
    if (node == nullptr) return fail(std::string("no such property: ") + name);
    *out = reinterpret_cast<jsb_prop*>(node);
    return JSB_OK;
  });
}

double jsb_prop_get(const jsb_prop* prop) {
  // getDoubleValue does not throw for numeric nodes; guard all the same.
  try {
    return reinterpret_cast<const SGPropertyNode*>(prop)->getDoubleValue();
  } catch (...) {
    return 0.0 / 0.0;
  }
}

int jsb_prop_set(jsb_prop* prop, double value) {
  enter();
  return guarded("writing a property", [&]() {
    if (!reinterpret_cast<SGPropertyNode*>(prop)->setDoubleValue(value)) {
      return fail("the property refused the value");
    }
    return JSB_OK;
  });
}

int jsb_fdm_get(const jsb_fdm* fdm, const char* name, double* value) {
  enter();
  if (fdm == nullptr || name == nullptr || value == nullptr) return fail("jsb_fdm_get: null argument");
  std::string what = std::string("reading property ") + name;
  return guarded(what.c_str(), [&]() {
    SGPropertyNode* node = fdm->exec->GetPropertyManager()->GetNode(std::string(name), false);
    if (node == nullptr) return fail(std::string("no such property: ") + name);
    *value = node->getDoubleValue();
    return JSB_OK;
  });
}

int jsb_fdm_set(jsb_fdm* fdm, const char* name, double value) {
  enter();
  if (fdm == nullptr || name == nullptr) return fail("jsb_fdm_set: null argument");
  std::string what = std::string("writing property ") + name;
  return guarded(what.c_str(), [&]() {
    SGPropertyNode* node = fdm->exec->GetPropertyManager()->GetNode(std::string(name), false);
    if (node == nullptr) return fail(std::string("no such property: ") + name);
    if (!node->setDoubleValue(value)) return fail(what + ": the property refused the value");
    return JSB_OK;
  });
}

}  // extern "C"
