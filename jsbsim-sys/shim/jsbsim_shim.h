/*
 * jsbsim_shim.h: the C interface of jsbsim-sys around JSBSim::FGFDMExec.
 *
 * This header is the only input bindgen sees. It includes no system header,
 * so generating the bindings needs nothing but libclang itself.
 *
 * Conventions
 * - Functions that can fail return an int status: JSB_OK (0) on success,
 *   JSB_ERROR otherwise; the message is then in jsb_last_error(), valid on
 *   the calling thread until its next call into the shim.
 * - No C++ exception ever crosses this interface: every entry point catches
 *   std::exception, std::string, const char* and anything else.
 * - Model and script loading, initial conditions and destruction are
 *   serialised behind one process-wide lock (JSBSim's loading is not
 *   thread-safe); stepping and property access are not locked, so separate
 *   instances may run on separate threads.
 * - JSBSim's log is routed through a per-thread logger that the shim installs
 *   on every thread that calls it, into the callback given to
 *   jsb_set_log_callback (messages are dropped while none is set).
 */
#ifndef JSBSIM_SHIM_H
#define JSBSIM_SHIM_H

#ifdef __cplusplus
extern "C" {
#endif

/** Success. */
#define JSB_OK 0
/** Failure: see jsb_last_error(). */
#define JSB_ERROR 1

/** Log levels, in JSBSim's order (BULK is the most verbose). */
#define JSB_LOG_BULK 0
#define JSB_LOG_DEBUG 1
#define JSB_LOG_INFO 2
#define JSB_LOG_WARN 3
#define JSB_LOG_ERROR 4
#define JSB_LOG_FATAL 5
#define JSB_LOG_STDOUT 6

/** One JSBSim flight dynamics instance (an FGFDMExec). */
typedef struct jsb_fdm jsb_fdm;

/** A cached handle to one property node of an instance. */
typedef struct jsb_prop jsb_prop;

/**
 * Receives one complete JSBSim log record: its level (JSB_LOG_*) and its
 * NUL-terminated UTF-8 text. Called on the thread that produced it.
 */
typedef void (*jsb_log_fn)(int level, const char *message);

/** The JSBSim version string this library was built from. */
const char *jsb_version(void);

/** The message of the last failed call on this thread ("" if none). */
const char *jsb_last_error(void);

/** Sets (or, with NULL, clears) the process-wide log callback. */
void jsb_set_log_callback(jsb_log_fn callback);

/**
 * Creates an instance whose aircraft/, engine/ and systems/ live under
 * root_dir. output_dir: where file outputs declared by aircraft or scripts
 * are written; NULL disables every such output (no file is created).
 */
int jsb_fdm_new(const char *root_dir, const char *output_dir, jsb_fdm **out);

/** Destroys an instance (NULL is accepted). */
void jsb_fdm_free(jsb_fdm *fdm);

/**
 * Loads a JSBSim script (which names its aircraft and initial conditions)
 * and runs the initial conditions. dt: the step in seconds, or 0 for the
 * script's own. ic_path: an initial-conditions file to use instead of the
 * script's, or NULL.
 */
int jsb_fdm_load_script(jsb_fdm *fdm, const char *script_path, double dt,
                        const char *ic_path);

/**
 * Loads an aircraft model by name (aircraft/NAME/NAME.xml under the root)
 * and an initial-conditions file (a path), then runs the initial conditions.
 * dt: the step in seconds (must be > 0).
 */
int jsb_fdm_load_model(jsb_fdm *fdm, const char *model, const char *ic_path,
                       double dt);

/**
 * Resets the loaded flight to its initial conditions (JSBSim's
 * ResetToInitialConditions): every model re-initialised, the script's events
 * re-armed and its time back to its start (or 0 without a script), outputs
 * kept as they were, then the initial conditions run.
 */
int jsb_fdm_reset(jsb_fdm *fdm);

/**
 * Advances one step. *running is set to 1 while the simulation (or its
 * script) goes on, 0 once the script has reached its end time.
 */
int jsb_fdm_run(jsb_fdm *fdm, int *running);

/** Simulation time, s. */
double jsb_fdm_sim_time(const jsb_fdm *fdm);

/** Integration step, s. */
double jsb_fdm_dt(const jsb_fdm *fdm);

/** Whether a property of that name exists (1) or not (0). */
int jsb_fdm_has_property(const jsb_fdm *fdm, const char *name);

/**
 * Looks up an existing property and returns a handle to it, valid for the
 * life of the instance. A name that does not exist is an error (JSBSim
 * itself would create it).
 */
int jsb_fdm_property(jsb_fdm *fdm, const char *name, jsb_prop **out);

/** Reads a property by handle (no lookup). */
double jsb_prop_get(const jsb_prop *prop);

/** Writes a property by handle (no lookup). */
int jsb_prop_set(jsb_prop *prop, double value);

/** Reads an existing property by name; a missing name is an error. */
int jsb_fdm_get(const jsb_fdm *fdm, const char *name, double *value);

/** Writes an existing property by name; a missing name is an error. */
int jsb_fdm_set(jsb_fdm *fdm, const char *name, double value);

#ifdef __cplusplus
}
#endif

#endif /* JSBSIM_SHIM_H */
