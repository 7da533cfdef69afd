/*
 * Marionette plugin ABI: the whole contract between the daemon (host) and a stage plugin.
 *
 * A plugin is a shared library that exports one symbol, `marionette_plugin_entry` (see
 * MARIONETTE_ENTRY_SYMBOL). The host reads it, checks the ABI version, calls init(), asks for the
 * stage factory and creates stages from it. Stages exchange plain C message structs through the
 * host; no C++ exception and no std:: type ever crosses this boundary.
 *
 * Versioning: the host accepts a plugin when abi.major equals MARIONETTE_ABI_MAJOR and abi.minor
 * is not newer than the host's MARIONETTE_ABI_MINOR. Minor revisions only append fields at the
 * end of structs that carry struct_size, so an older plugin keeps working with a newer host.
 *
 * Threads, as tagged on every function below:
 *   [main-thread]     the daemon's control thread: start-up, shutdown, registry, and the
 *                     runtime edits that replace a stage (PUT /api/pipeline/stages/{id}): the
 *                     successor is created and started while the pipeline runs, and the
 *                     replaced stage is stopped and destroyed after it was swapped out.
 *   [pipeline-thread] the one executor of a pipeline; all messages, ticks and REST handlers of
 *                     the stages of that pipeline run on it, one at a time, so stage code needs
 *                     no locks for its own state.
 *   [any-thread]      may be called from any thread, concurrently.
 * A source stage (a sensor) may run its own I/O threads; from those it may only call the
 * [any-thread] host functions (emit copies the message and queues it for the pipeline thread).
 *
 * Lifetime: pointers inside a message are valid only for the duration of the call that carries
 * it. Strings are UTF-8 and NUL-terminated.
 */
#ifndef MARIONETTE_PLUGIN_H
#define MARIONETTE_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MARIONETTE_ABI_MAJOR 1
#define MARIONETTE_ABI_MINOR 4

/* The one symbol a module exports. */
#define MARIONETTE_ENTRY_SYMBOL "marionette_plugin_entry"

/* Factory id passed to mar_plugin_entry.get_factory. */
#define MARIONETTE_STAGE_FACTORY_ID "marionette.stage-factory/1"

/* Well-known stage extension ids (see the extension structs at the end of this file). */
#define MARIONETTE_EXT_REST "marionette.rest/1"
#define MARIONETTE_EXT_SKELETON "marionette.skeleton/1"
#define MARIONETTE_EXT_STATE "marionette.state/1"
#define MARIONETTE_EXT_OPENAPI "marionette.openapi/1"

#if defined(_WIN32)
#define MARIONETTE_EXPORT __declspec(dllexport)
#else
#define MARIONETTE_EXPORT __attribute__((visibility("default")))
#endif

typedef struct mar_version {
  uint32_t major;
  uint32_t minor;
} mar_version;

typedef enum mar_status {
  MAR_OK = 0,
  MAR_DROPPED = 1,    /* the message was refused on purpose (counted as dropped, not error) */
  MAR_ERROR = 2,      /* something failed; the error's message says what */
  MAR_BAD_PARAMS = 3, /* create(): the parameters are invalid */
  MAR_UNSUPPORTED = 4 /* the request is not something this stage does */
} mar_status;

/* Filled by the plugin when a call fails. message is always NUL-terminated. */
typedef struct mar_error {
  mar_status code;
  char message[512];
} mar_error;

typedef enum mar_log_level {
  MAR_LOG_TRACE = 0,
  MAR_LOG_DEBUG = 1,
  MAR_LOG_INFO = 2,
  MAR_LOG_WARN = 3,
  MAR_LOG_ERROR = 4
} mar_log_level;

/* What a stage reports through mar_host.health (ABI 1.1). */
typedef enum mar_health {
  MAR_HEALTH_OK = 0,      /* doing its work */
  MAR_HEALTH_DEGRADED = 1 /* running, but cannot do its work: a peer it needs is away */
} mar_health;

/* ---------------------------------------------------------------------------------------------
 * Messages. SI units; quaternions are (w, x, y, z) inside the process.
 * ------------------------------------------------------------------------------------------- */

typedef enum mar_message_type {
  MAR_MSG_IMU = 1,     /* mar_imu_sample: raw sensor sample (sensor -> fusion) */
  MAR_MSG_MOTION = 2,  /* mar_motion_sample: fused motion (fusion -> recognizer, synthesizer) */
  MAR_MSG_GESTURE = 3, /* mar_gesture_event (recognizer -> synthesizer, sinks) */
  MAR_MSG_POSE = 4     /* mar_pose_frame (synthesizer -> sinks, WebSocket clients) */
} mar_message_type;

/* Bit masks of message types, for mar_stage_descriptor.accepts / .emits. */
#define MAR_MASK(type) (1u << (uint32_t)(type))

/* Button bit 0 is the gesture button (press starts a gesture, release ends it). */
#define MAR_BUTTON_GESTURE 1u

/* mar_imu_sample.flags */
#define MAR_IMU_HAS_MAG 1u         /* mag[] holds a measurement */
#define MAR_IMU_HAS_TEMPERATURE 2u /* temperature holds a measurement */
#define MAR_IMU_HOST_TIME 4u       /* the sensor sent no time: t is the host's receive time */
/* ABI 1.2: the stream starts again here (a replay's next pass, a sensor that reconnected): no
 * sample before this one belongs with it, so filters restart and a gesture in progress ends. */
#define MAR_IMU_DISCONTINUITY 8u
/* With MAR_IMU_DISCONTINUITY: the new stream may come from another sensor (a recording spliced
 * from several): what belongs to the sensor, such as a gyro bias estimate, starts afresh too. A
 * stage that does not know this bit sees a plain discontinuity. */
#define MAR_IMU_OTHER_SENSOR 16u

typedef struct mar_imu_sample {
  double t;           /* sensor time, s (monotonic per source) */
  double host_t;      /* host monotonic time when the sample was received, s */
  uint64_t seq;       /* sequence number: the sensor's own, or the source's running count */
  double gyro[3];     /* angular rate, rad/s, sensor frame */
  double accel[3];    /* specific force (gravity included), m/s^2, sensor frame */
  double mag[3];      /* magnetic field, uT, sensor frame; NaN when absent */
  double temperature; /* degrees Celsius; NaN when absent */
  uint32_t buttons;   /* button state after this sample */
  uint32_t pressed;   /* buttons that went down with this sample */
  uint32_t released;  /* buttons that went up with this sample */
  uint32_t flags;     /* MAR_IMU_* */
} mar_imu_sample;

/* mar_motion_sample.flags */
#define MAR_MOTION_REST 1u          /* the sensor is at rest */
#define MAR_MOTION_MAG_USED 2u      /* the magnetometer corrected this estimate */
#define MAR_MOTION_MAG_DISTURBED 4u /* a magnetic disturbance is being rejected */
#define MAR_MOTION_DISCONTINUITY 8u /* ABI 1.2: fused from a MAR_IMU_DISCONTINUITY sample, afresh */

typedef struct mar_motion_sample {
  double t;                    /* sensor time of the sample, s */
  mar_imu_sample imu;          /* the calibrated, filtered sample the estimate was made from */
  double q[4];                 /* orientation, sensor frame to earth frame (ENU), w x y z */
  double euler[3];             /* roll, pitch, yaw of q, rad (aerospace ZYX sequence) */
  double linear_accel[3];      /* gravity-free acceleration, earth frame (ENU), m/s^2 */
  double linear_accel_body[3]; /* gravity-free acceleration, sensor frame, m/s^2 */
  double gyro_bias[3];         /* current gyro bias estimate, rad/s */
  uint32_t flags;              /* MAR_MOTION_* */
} mar_motion_sample;

typedef enum mar_gesture_kind {
  MAR_GESTURE_START = 1,      /* a segment began */
  MAR_GESTURE_END = 2,        /* a segment ended (recognized or rejected follows) */
  MAR_GESTURE_PARTIAL = 3,    /* early recognition: leading class while the segment goes on */
  MAR_GESTURE_RECOGNIZED = 4, /* the segment matched a class within its threshold */
  MAR_GESTURE_REJECTED = 5    /* the segment fell in the null class */
} mar_gesture_kind;

typedef struct mar_gesture_candidate {
  const char* name; /* class name */
  double distance;  /* normalised DTW distance to the class's nearest template */
  double threshold; /* the class's rejection threshold */
} mar_gesture_candidate;

typedef struct mar_gesture_event {
  double t; /* sensor time of the sample that caused the event, s */
  mar_gesture_kind kind;
  const char* name; /* class: matched (recognized), leading (partial), nearest (rejected);
                       NULL for start and end */
  double distance;  /* normalised DTW distance to that class; NaN for start and end */
  double threshold; /* that class's rejection threshold; NaN for start and end */
  double start_t;   /* segment start, sensor time, s */
  double end_t;     /* segment end (or current time while partial), s */
  double progress;  /* partial: fraction of the template matched so far, 0..1 */
  /* Variation features relative to the matched template (NaN when unknown). */
  double speed;          /* template duration / gesture duration (1.5 = 1.5x faster) */
  double duration;       /* gesture duration, s */
  double amplitude;      /* gesture energy relative to the template's */
  double orientation[3]; /* mean orientation offset from the template, roll pitch yaw, rad */
  uint32_t sub_segments; /* segments merged into this gesture (pauses inside it + 1) */
  uint32_t candidate_count;
  const mar_gesture_candidate* candidates; /* nearest classes, best first */
} mar_gesture_event;

typedef struct mar_bone {
  const char* name; /* VRM humanoid bone name, e.g. "hips", "leftUpperArm" */
  int32_t parent;   /* index of the parent bone, -1 for the root */
  double rest[3];   /* offset from the parent in the rest (T) pose, metres, avatar frame */
} mar_bone;

typedef struct mar_skeleton {
  uint32_t bone_count;
  const mar_bone* bones; /* parents come before their children */
} mar_skeleton;

typedef struct mar_pose_frame {
  double t;                     /* sensor time of the sample that caused the frame, s */
  uint64_t seq;                 /* frame counter of the emitting stage */
  const mar_skeleton* skeleton; /* bones, in the order of rotations; valid while the stage lives */
  double root[3];               /* root (hips) position, metres, avatar frame (+Y up, faces +Z) */
  uint32_t bone_count;          /* == skeleton->bone_count */
  const double (*rotations)[4]; /* local rotation per bone relative to the rest pose, w x y z */
} mar_pose_frame;

typedef struct mar_message {
  mar_message_type type;
  union {
    const mar_imu_sample* imu;
    const mar_motion_sample* motion;
    const mar_gesture_event* gesture;
    const mar_pose_frame* pose;
    const void* any;
  } as;
} mar_message;

/* ---------------------------------------------------------------------------------------------
 * Host table: what the daemon offers each stage. One per stage instance.
 * ------------------------------------------------------------------------------------------- */

/* Declared first: the structs below name themselves in their function pointers (valid C and C++). */
typedef struct mar_stage mar_stage;
typedef struct mar_host mar_host;
typedef struct mar_stage_factory mar_stage_factory;
typedef struct mar_http_responder mar_http_responder; /* marionette.rest/1, below */

struct mar_host {
  uint32_t struct_size; /* sizeof(mar_host) of the host; check before using appended fields */
  void* host_data;      /* opaque, for the host's own use */

  /* [any-thread] Log a line attributed to this stage. */
  void (*log)(const mar_host* host, mar_log_level level, const char* message);

  /* [any-thread] Send a message downstream. On the pipeline thread, delivery is synchronous
   * (the message goes to every later stage that accepts its type before emit returns). From any
   * other thread, the message is copied and queued for the pipeline thread; MAR_DROPPED means
   * the queue was full and the message was counted as dropped. */
  mar_status (*emit)(const mar_host* host, const mar_message* message);

  /* [any-thread] Monotonic clock of the host, seconds. */
  double (*now)(const mar_host* host);

  /* [any-thread] Add delta to one of this stage's counters. name is e.g. "dropped"; reason may
   * be NULL or a short snake_case label such as "malformed" (counted separately per reason).
   * Counters appear in GET /api/pipeline and /metrics. */
  void (*count)(const mar_host* host, const char* name, const char* reason, uint64_t delta);

  /* [any-thread] Set one of this stage's gauges (e.g. "connected" = 1). */
  void (*gauge)(const mar_host* host, const char* name, double value);

  /* [pipeline-thread] Find an extension offered by another stage of the same pipeline (the
   * nearest upstream first, then downstream). Returns NULL when none offers ext_id; otherwise
   * stores that stage in *peer (if peer is not NULL). */
  const void* (*peer_extension)(const mar_host* host, const char* ext_id, mar_stage** peer);

  /* Directory where this stage may persist state (exists, owned by this stage alone). */
  const char* data_dir;
  /* This stage's id in the pipeline (e.g. "recognizer") and the pipeline's name. */
  const char* stage_id;
  const char* pipeline_name;

  /* ABI 1.1. [any-thread] Report whether the stage can do its work: MAR_HEALTH_DEGRADED with a
   * reason for a user ("broker 127.0.0.1:1883 unreachable: Connection refused") while a peer it
   * needs is away, MAR_HEALTH_OK when it is back. GET /api/health says "degraded" and lists the
   * stage meanwhile; the host logs each change once (at a bounded rate), so a stage may report
   * on every attempt. */
  void (*health)(const mar_host* host, mar_health health, const char* reason);

  /* ABI 1.3. [pipeline-thread] Keep a change the stage made to its own params (a calibration it
   * measured) across restarts. params_patch_json is a JSON merge patch (RFC 7396) over the stage's
   * params; the host checks the result against the stage's schema and writes it to the runtime
   * overlay (as PUT /api/pipeline/stages/{id} does) before it returns. The stage is not created
   * again: it applies the change itself, after MAR_OK. MAR_BAD_PARAMS (error names the field)
   * when the patched params fail the schema, MAR_ERROR when they could not be written; nothing
   * changed then. */
  mar_status (*save_params)(const mar_host* host, const char* params_patch_json, mar_error* error);

  /* ABI 1.4. [pipeline-thread] Takes over the request being handled, so that the stage may answer
   * it later instead of inside handle(): call it inside marionette.rest/1's handle() with the
   * responder handle() was given. Returns a responder owned by the host, whose respond must be
   * called exactly once, later, from any thread ([any-thread]); the host frees it then. The
   * responder given to handle() must not be used after a successful call. NULL when the request
   * cannot be taken over (not called inside handle(), or not the responder of the host's request):
   * answer inside handle() then, as before 1.4. A stage that defers a request must answer it before
   * its stop() returns. Used to answer an edit once its write is durable (sdk::write_behind). */
  const mar_http_responder* (*defer_response)(const mar_host* host, const mar_http_responder* responder);

  /* ABI 1.4. [any-thread] Runs fn(data) on the pipeline thread, after what is queued there already
   * (messages, ticks, REST requests), and between two of them. MAR_OK: fn will run exactly once.
   * MAR_ERROR: the pipeline is not running (not started yet, or stopping): fn will not run, and
   * data is the caller's again. */
  mar_status (*post)(const mar_host* host, void (*fn)(void* data), void* data);

  /* ABI 1.4. [pipeline-thread] save_params without waiting for the disk: the patched params are
   * checked against the stage's schema now (MAR_BAD_PARAMS, error names the field; nothing changed
   * and done is not called), then the overlay is written on another thread and MAR_OK returns at
   * once. done(data, status, message) is called exactly once, [any-thread], when the write is
   * durable (MAR_OK, message "") or has failed (MAR_ERROR; message names the file and the reason,
   * and the host's params are as before). A later save queued while an earlier one's write fails
   * is refused too (MAR_ERROR): it was made on top of a change that is not kept. The stage applies
   * its change after done's MAR_OK, as it does after save_params' MAR_OK. The host's params (GET
   * /api/pipeline) show the patch once it is durable. */
  mar_status (*save_params_async)(const mar_host* host, const char* params_patch_json,
                                  void (*done)(void* data, mar_status status, const char* message),
                                  void* data, mar_error* error);
};

/* ---------------------------------------------------------------------------------------------
 * Stages.
 * ------------------------------------------------------------------------------------------- */

typedef enum mar_stage_kind {
  MAR_KIND_SENSOR = 1,
  MAR_KIND_FUSION = 2,
  MAR_KIND_RECOGNIZER = 3,
  MAR_KIND_SYNTHESIZER = 4,
  MAR_KIND_SINK = 5
} mar_stage_kind;

typedef struct mar_stage_descriptor {
  uint32_t struct_size;
  const char* id; /* e.g. "sensor.tcp": unique across all plugins */
  mar_stage_kind kind;
  const char* version;       /* the stage's own version, e.g. "1.2.0" */
  const char* description;   /* one line for humans */
  const char* params_schema; /* JSON Schema (the subset in docs/plugins.md) of the params object */
  uint32_t accepts;          /* MAR_MASK() of the message types the stage wants delivered */
  uint32_t emits;            /* MAR_MASK() of the message types the stage may emit */
} mar_stage_descriptor;

/* A live stage. Created by the factory; every function pointer may be NULL when unused. */
struct mar_stage {
  uint32_t struct_size;
  void* impl; /* the plugin's own object */

  /* [main-thread] Begin work (open sockets, start I/O threads). Called once, after every stage
   * of the pipeline was created and before any message is delivered. */
  mar_status (*start)(mar_stage* stage, mar_error* error);

  /* [pipeline-thread] Handle one message whose type is in the descriptor's accepts mask. */
  mar_status (*process)(mar_stage* stage, const mar_message* message, mar_error* error);

  /* [pipeline-thread] Called every tick_interval seconds (if > 0) with the host's clock. */
  void (*tick)(mar_stage* stage, double now);
  double tick_interval; /* seconds; 0 = never */

  /* [main-thread] Stop work: join threads, flush files. No message is delivered after it. */
  void (*stop)(mar_stage* stage);

  /* [main-thread] Free the stage. Called once, after stop. */
  void (*destroy)(mar_stage* stage);

  /* [any-thread] An extension struct by id (MARIONETTE_EXT_*), or NULL. The pointer stays
   * valid while the stage lives; the extension's functions carry their own thread tags. */
  const void* (*get_extension)(const mar_stage* stage, const char* id);
};

struct mar_stage_factory {
  uint32_t struct_size;

  /* [main-thread] Number of stage types and their descriptors (valid while the module lives). */
  uint32_t (*count)(const mar_stage_factory* factory);
  const mar_stage_descriptor* (*descriptor)(const mar_stage_factory* factory, uint32_t index);

  /* [main-thread] Create a stage of type descriptor(index). params_json is a JSON object text
   * already validated against the schema, with defaults filled in. host outlives the stage.
   * Returns NULL and fills error on failure (MAR_BAD_PARAMS for invalid params). */
  mar_stage* (*create)(const mar_stage_factory* factory, uint32_t index, const mar_host* host,
                       const char* params_json, mar_error* error);
};

/* The exported entry point. */
typedef struct mar_plugin_entry {
  mar_version abi; /* MARIONETTE_ABI_MAJOR / MINOR the plugin was built against */
  uint32_t struct_size;
  const char* name;    /* module name, e.g. "marionette-sensors" */
  const char* version; /* module version */

  /* [main-thread] Called once after loading, with the module's file path. false = failed. */
  int (*init)(const char* module_path);
  /* [main-thread] Called once before unloading, after every stage of the module is destroyed. */
  void (*deinit)(void);
  /* [main-thread] A factory by id (MARIONETTE_STAGE_FACTORY_ID), or NULL. */
  const void* (*get_factory)(const char* factory_id);
} mar_plugin_entry;

/* ---------------------------------------------------------------------------------------------
 * Extensions (looked up with mar_stage.get_extension).
 * ------------------------------------------------------------------------------------------- */

/* marionette.rest/1: REST resources a stage serves under /api. */
typedef struct mar_http_request {
  const char* method; /* "GET", "POST", ... */
  const char* target; /* path and query as received */
  const char* body;   /* not NUL-terminated; body_size bytes */
  size_t body_size;
  const char* content_type; /* "" when absent */
  uint32_t param_count;     /* route parameters, in the order of the pattern's {names} */
  const char* const* param_names;
  const char* const* param_values; /* percent-decoded */
} mar_http_request;

struct mar_http_responder {
  void* context;
  /* [pipeline-thread] Answer the request; call exactly once, inside handle(). body need not be
   * NUL-terminated. Errors use the body {"error": "...", "detail": ...}. A responder returned by
   * mar_host.defer_response (ABI 1.4) is [any-thread] instead, and answered later. */
  void (*respond)(void* context, int status, const char* content_type, const char* body, size_t body_size);
};

typedef struct mar_rest_route {
  const char* method;   /* "GET", "POST", "PUT", "DELETE" */
  const char* pattern;  /* e.g. "/api/templates/{name}" */
  int mutating;         /* nonzero: needs the API token when one is configured */
  const char* consumes; /* media type a request body must have, e.g. "application/json";
                           NULL or "" = any (the host answers 415 for another) */
} mar_rest_route;

typedef struct mar_rest_extension {
  uint32_t route_count;
  const mar_rest_route* routes;
  /* [pipeline-thread] Handle a request matched to routes[route]. */
  void (*handle)(mar_stage* stage, uint32_t route, const mar_http_request* request,
                 const mar_http_responder* responder);
} mar_rest_extension;

/* marionette.openapi/1: the OpenAPI 3.0 description of the routes of marionette.rest/1, which the
 * daemon adds to the document it serves (GET /api/openapi.yaml), under each route's own pattern and
 * the stage instance's prefix (/api/pipelines/{pipeline}/stages/{id}/...). A route it does not
 * describe is listed with a generated summary. */
typedef struct mar_openapi_extension {
  /* [main-thread] A JSON object text: OpenAPI Path Item Objects keyed by route pattern (as in
   * mar_rest_route.pattern), e.g. {"/api/smooth/state": {"get": {"summary": ..., "responses": ...}}}.
   * Schemas are inline or refer to the daemon's components ("#/components/schemas/Error").
   * Valid while the stage lives. */
  const char* (*paths)(const mar_stage* stage);
} mar_openapi_extension;

/* marionette.skeleton/1: the avatar skeleton a stage's pose frames use. */
typedef struct mar_skeleton_extension {
  /* [any-thread] The skeleton; valid while the stage lives and never changes. */
  const mar_skeleton* (*skeleton)(const mar_stage* stage);
} mar_skeleton_extension;

/* marionette.state/1: what a stage persists, for status pages and backups. */
typedef struct mar_state_extension {
  /* [pipeline-thread] A JSON object text describing the persisted state (e.g. counts, files);
   * written into buffer (NUL-terminated, truncated to size). Returns the full length. */
  size_t (*describe)(const mar_stage* stage, char* buffer, size_t size);
} mar_state_extension;

#ifdef __cplusplus
}
#endif

#endif /* MARIONETTE_PLUGIN_H */
