openapi: 3.0.3
info:
  title: Marionette
  version: "1.0"
  description: |
    The network API of the Marionette daemon (`marionette serve`): the daemon's own resources,
    the resources its stages serve (recognizer templates and recordings, synthesizer clips and
    mappings, recordings of sink.recorder, the pose replay of sensor.pose_replay) and the
    WebSocket stream `/ws`. The daemon serves this document at `GET /api/openapi.yaml`. Bodies are JSON
    unless said otherwise. Errors are `{"error": "...", "detail": ...}`. When `server.api_token`
    is set, every mutating request and `/ws` need it (`Authorization: Bearer <token>`; `/ws` also
    takes `?token=`). Every request passes a Host check (403 `host not allowed`), every mutating
    request and upgrade an Origin check (403 `origin not allowed`); JSON bodies need
    `application/json` (415) and nest at most 64 levels (400); see docs/api.md, "Security". A stage's resources
    exist only while a stage that serves them is in the pipeline; `GET /api/routes` lists what
    a running daemon serves. docs/api.md is the prose version of this file.
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
tags:
  - name: daemon
  - name: recognizer
    description: served by recognizer.dtw
  - name: synthesizer
    description: served by synthesizer.ica
  - name: recorder
    description: served by sink.recorder
  - name: replay
    description: served by sensor.pose_replay
paths:
  /api/health:
    get:
      tags: [daemon]
      summary: Liveness and the state of each pipeline
      responses:
        "200":
          description: ok, or degraded when a pipeline is not running
          content:
            application/json:
              schema:
                type: object
                required: [status, version, uptime_s, pipelines, auth]
                properties:
                  status: {type: string, enum: [ok, degraded]}
                  version: {type: string}
                  uptime_s: {type: number}
                  auth:
                    type: object
                    properties:
                      token_required: {type: boolean, description: "server.api_token is set: writes and /ws need it"}
                  pipelines:
                    type: array
                    items:
                      type: object
                      properties:
                        name: {type: string}
                        running: {type: boolean}
              example: {"status": "ok", "version": "0.1.0", "uptime_s": 12.5, "pipelines": [{"name": "default", "running": true}], "auth": {"token_required": false}}
  /api/plugins:
    get:
      tags: [daemon]
      summary: Modules, stage types and configured stages, with the reason of every refusal
      responses:
        "200":
          description: the registry
          content:
            application/json:
              schema:
                type: object
                properties:
                  host_abi: {type: object}
                  modules:
                    type: array
                    items:
                      type: object
                      properties:
                        origin: {type: string}
                        status: {type: string, enum: [ok, not_found, load_failed, missing_entry, incompatible_abi, init_failed, no_factory]}
                        reason: {type: string, nullable: true}
                        name: {type: string}
                        version: {type: string}
                        stages: {type: array, items: {type: string}}
                  stages:
                    type: array
                    items:
                      type: object
                      properties:
                        id: {type: string}
                        kind: {type: string, enum: [sensor, fusion, recognizer, synthesizer, sink]}
                        version: {type: string}
                        description: {type: string}
                        params_schema: {type: object}
                  configured:
                    type: array
                    items:
                      type: object
                      properties:
                        pipeline: {type: string}
                        id: {type: string}
                        stage: {type: string}
                        status: {type: string, enum: [ok, not_found, bad_params, create_failed, start_failed, stopped]}
                        reason: {type: string, nullable: true}
  /api/pipeline:
    get:
      tags: [daemon]
      summary: One pipeline's stages with their effective params, counters, rates and gauges
      parameters:
        - {name: name, in: query, required: false, schema: {type: string}, description: "pipeline name (default the first)"}
      responses:
        "200":
          description: the pipeline
          content:
            application/json:
              schema:
                type: object
                properties:
                  name: {type: string}
                  running: {type: boolean}
                  stages:
                    type: array
                    items:
                      type: object
                      properties:
                        id: {type: string}
                        stage: {type: string}
                        status: {type: string}
                        params: {type: object}
                        counters:
                          type: object
                          properties:
                            received: {type: integer}
                            emitted: {type: integer}
                            dropped: {type: integer}
                            errors: {type: integer}
                        rates: {type: object}
                        details: {type: object, description: "named counters per reason, e.g. dropped.malformed"}
                        gauges: {type: object}
                        last_error: {type: string, nullable: true}
                  queue: {type: object}
                  clients: {type: object, description: "WebSocket clients and frames sent"}
                  pipelines: {type: array, items: {type: string}}
        "404": {$ref: "#/components/responses/Error"}
  /api/skeleton:
    get:
      tags: [daemon, synthesizer]
      summary: The avatar skeleton (the synthesizer serves it when present, with its joint groups)
      parameters:
        - {name: pipeline, in: query, required: false, schema: {type: string}}
      responses:
        "200":
          description: bones in skeleton order (the order of binary pose frames)
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Skeleton"}
        "404": {$ref: "#/components/responses/Error"}
  /api/routes:
    get:
      tags: [daemon]
      summary: Every REST route the daemon serves (its own and its stages')
      responses:
        "200":
          description: the route table
          content:
            application/json:
              schema:
                type: object
                properties:
                  routes:
                    type: array
                    items:
                      type: object
                      required: [method, pattern, mutating]
                      properties:
                        method: {type: string}
                        pattern: {type: string, description: "path with {name} segments"}
                        mutating: {type: boolean, description: "needs the API token when one is set"}
                        consumes: {type: string, nullable: true, description: "required body media type"}
              example: {"routes": [{"method": "GET", "pattern": "/api/health", "mutating": false, "consumes": null}]}
  /api/openapi.yaml:
    get:
      tags: [daemon]
      summary: This document, as built into the daemon
      responses:
        "200":
          description: the OpenAPI 3 document
          content:
            application/yaml:
              schema: {type: string}
  /metrics:
    get:
      tags: [daemon]
      summary: Prometheus text format
      responses:
        "200":
          description: per-stage counters, WebSocket clients, frames sent and dropped, HTTP counters
          content:
            text/plain:
              schema: {type: string}
  /ws:
    get:
      tags: [daemon]
      summary: The stream (WebSocket upgrade)
      description: |
        After the upgrade the server sends a `skeleton` text message, then `pose` frames (one per
        sensor sample and on the idle timer) and `gesture` events, plus `motion` and `imu` when
        subscribed. With `encoding=binary`, pose frames are binary messages in the MPOS layout
        (see components.schemas.BinaryPose); every other message stays JSON text. Clients may send
        `{"type": "subscribe", "topics": [...]}` (reply `subscribed`) and `{"type": "ping", "t": T}`
        (reply `pong`); anything else is answered with an `error` message. A slow client keeps
        only the newest pose waiting.
      parameters:
        - {name: topics, in: query, required: false, schema: {type: string, default: "pose,gesture"}, description: "comma list of pose, gesture, motion, imu"}
        - {name: pipeline, in: query, required: false, schema: {type: string}}
        - {name: encoding, in: query, required: false, schema: {type: string, enum: [json, binary], default: json}, description: "how pose frames travel"}
        - {name: token, in: query, required: false, schema: {type: string}, description: "server.api_token, for browsers (which cannot set headers on a WebSocket)"}
      responses:
        "101":
          description: switched to WebSocket; the messages are described by Skeleton, PoseMessage, GestureMessage and BinaryPose
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /api/templates:
    get:
      tags: [recognizer]
      summary: Gesture classes, or with export=1 the whole template set
      parameters:
        - {name: export, in: query, required: false, schema: {type: string, enum: ["1"]}}
      responses:
        "200":
          description: the classes
          content:
            application/json:
              schema:
                type: object
                properties:
                  templates: {type: array, items: {$ref: "#/components/schemas/TemplateSummary"}}
                  dims: {type: integer}
                  limits:
                    type: object
                    description: what REST may add (422 beyond)
                    properties:
                      classes: {type: integer}
                      examples_per_class: {type: integer}
                      samples_per_example: {type: integer}
                      examples_per_request: {type: integer}
                  unreadable:
                    type: array
                    description: store entries that did not read at start (class and field), left out
                    items: {type: string}
    post:
      tags: [recognizer]
      summary: Add a class from examples, or import an export ({"classes", "replace"})
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              properties:
                name: {type: string}
                examples: {type: array, items: {$ref: "#/components/schemas/Example"}}
                threshold: {type: number}
                classes: {type: array, items: {type: object}}
                replace: {type: boolean}
      responses:
        "201": {description: "the class summary, or {imported, classes} for an import"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/templates/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}}
    get:
      tags: [recognizer]
      summary: One class with its examples' data
      responses:
        "200": {description: "the class"}
        "404": {$ref: "#/components/responses/Error"}
    put:
      tags: [recognizer]
      summary: Replace a class's examples or threshold (null learns it again)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              properties:
                examples: {type: array, items: {$ref: "#/components/schemas/Example"}}
                threshold: {type: number, nullable: true}
      responses:
        "200": {description: "the class summary"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
    delete:
      tags: [recognizer]
      summary: Remove a class
      responses:
        "200": {description: "{\"deleted\": name}"}
        "404": {$ref: "#/components/responses/Error"}
  /api/templates/{name}/examples:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}}
    post:
      tags: [recognizer]
      summary: Add one example to a class (only that class is retrained)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Example"}
      responses:
        "201": {description: "the class summary"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/recordings:
    post:
      tags: [recognizer]
      summary: Capture the next gesture (mode next) or every sample until stop (mode manual) as an example
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [template]
              properties:
                template: {type: string}
                mode: {type: string, enum: [next, manual], default: next}
      responses:
        "202": {description: "{\"recording\": {template, mode}}"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/recordings/stop:
    post:
      tags: [recognizer]
      summary: Stop the example capture
      responses:
        "200": {description: "{\"stopped\", \"example\": null} (mode next)"}
        "201": {description: "{\"stopped\", \"example\": id} (mode manual)"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/clips:
    get:
      tags: [synthesizer]
      summary: The motion database
      responses:
        "200":
          description: "{\"clips\": [clip]}"
          content:
            application/json:
              schema:
                type: object
                properties:
                  clips: {type: array, items: {$ref: "#/components/schemas/Clip"}}
    post:
      tags: [synthesizer]
      summary: Upload a BVH clip (retargeted onto the avatar once)
      parameters:
        - {name: name, in: query, required: true, schema: {type: string, pattern: "^[A-Za-z0-9_-]{1,64}$"}}
        - {name: replace, in: query, required: false, schema: {type: string, enum: ["true"]}}
      requestBody:
        required: true
        content:
          text/plain:
            schema: {type: string, description: "BVH text"}
      responses:
        "200": {description: "the replaced clip"}
        "201": {description: "the new clip"}
        "400": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/clips/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}}
    get:
      tags: [synthesizer]
      summary: One clip; with format=bvh the retargeted clip as BVH
      parameters:
        - {name: format, in: query, required: false, schema: {type: string, enum: [bvh]}}
      responses:
        "200":
          description: the clip
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Clip"}
            text/plain:
              schema: {type: string}
        "404": {$ref: "#/components/responses/Error"}
    delete:
      tags: [synthesizer]
      summary: Remove an uploaded clip
      responses:
        "204": {description: "removed"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
  /api/mappings:
    get:
      tags: [synthesizer]
      summary: Gesture-to-motion mappings
      responses:
        "200": {description: "{\"mappings\": [mapping]}"}
    post:
      tags: [synthesizer]
      summary: Add a mapping (id m1, m2, ... when not given)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Mapping"}
      responses:
        "201": {description: "the stored mapping"}
        "400": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/mappings/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      tags: [synthesizer]
      summary: One mapping
      responses:
        "200": {description: "the mapping"}
        "404": {$ref: "#/components/responses/Error"}
    put:
      tags: [synthesizer]
      summary: Replace a mapping (an id in the body must match the path)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Mapping"}
      responses:
        "200": {description: "the stored mapping"}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
    delete:
      tags: [synthesizer]
      summary: Remove a mapping
      responses:
        "204": {description: "removed"}
        "404": {$ref: "#/components/responses/Error"}
  /api/recordings/poses:
    get:
      tags: [recorder]
      summary: Saved pose recordings and the one in progress
      responses:
        "200":
          description: the recordings
          content:
            application/json:
              schema:
                type: object
                properties:
                  recordings:
                    type: array
                    items:
                      type: object
                      properties:
                        name: {type: string}
                        bytes: {type: integer}
                        files: {type: array, items: {type: string}}
                  recording:
                    type: object
                    nullable: true
                    description: the recording in progress
                    properties:
                      name: {type: string}
                      frames: {type: integer, description: "poses recorded"}
                      topics: {$ref: "#/components/schemas/RecordingTopics"}
                      messages: {$ref: "#/components/schemas/RecordingCounts"}
              examples:
                idle:
                  value: {"recordings": [{"name": "take-1", "bytes": 81234, "files": ["take-1.ndjson", "take-1.bvh"]}], "recording": null}
                recording:
                  value: {"recordings": [], "recording": {"name": "take-2", "frames": 120, "topics": ["pose", "gesture"], "messages": {"pose": 120, "gesture": 3, "motion": 0, "imu": 0}}}
    post:
      tags: [recorder]
      summary: Start recording what the pipeline produces (its poses unless topics says otherwise)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [name]
              properties:
                name: {type: string, pattern: "^[A-Za-z0-9_-]{1,64}$"}
                topics:
                  allOf: [{$ref: "#/components/schemas/RecordingTopics"}]
                  description: the streams to record; default the stage's `topics` param (pose)
            examples:
              poses:
                value: {"name": "take-1"}
              everything:
                value: {"name": "session-3", "topics": ["imu", "motion", "gesture", "pose"]}
      responses:
        "201":
          description: recording
          content:
            application/json:
              schema:
                type: object
                required: [recording, topics]
                properties:
                  recording: {type: string}
                  topics: {$ref: "#/components/schemas/RecordingTopics"}
              example: {"recording": "session-3", "topics": ["pose", "gesture", "motion", "imu"]}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/recordings/poses/stop:
    post:
      tags: [recorder]
      summary: Stop and save the recording (written atomically as <name>.ndjson)
      responses:
        "200":
          description: the saved recording
          content:
            application/json:
              schema:
                type: object
                required: [name, frames, topics, messages, dropped, bones, duration_s, files]
                properties:
                  name: {type: string}
                  frames: {type: integer, description: "poses recorded"}
                  topics: {$ref: "#/components/schemas/RecordingTopics"}
                  messages: {$ref: "#/components/schemas/RecordingCounts"}
                  dropped: {type: integer, description: "messages over max_frames"}
                  bones: {type: integer}
                  duration_s: {type: number, description: "from the first pose to the last"}
                  files: {type: array, items: {type: string}}
              example: {"name": "take-1", "frames": 1200, "topics": ["pose"], "messages": {"pose": 1200, "gesture": 0, "motion": 0, "imu": 0}, "dropped": 0, "bones": 19, "duration_s": 11.99, "files": ["take-1.ndjson", "take-1.bvh"]}
        "409": {$ref: "#/components/responses/Error"}
  /api/recordings/poses/{file}:
    parameters:
      - {name: file, in: path, required: true, schema: {type: string}, description: "<name>.ndjson (raw) or <name>.bvh (export)"}
    get:
      tags: [recorder]
      summary: A recording, raw or as BVH
      responses:
        "200":
          description: |
            NDJSON: the skeleton message (when the recording holds poses), then one message per
            line in arrival order, each with its `type` (pose, gesture, motion, imu; the /ws
            messages, numbers at full precision); or the poses as a BVH file
          content:
            application/x-ndjson:
              schema: {type: string}
            text/plain:
              schema: {type: string, description: "BVH"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/replays/poses:
    get:
      tags: [replay]
      summary: The pose recording sensor.pose_replay plays, and where the replay is
      responses:
        "200":
          description: the replay
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Replay"}
  /api/replays/poses/start:
    post:
      tags: [replay]
      summary: Play the recording from its first frame (a replay in progress starts again)
      requestBody:
        required: false
        content:
          application/json:
            schema:
              type: object
              properties:
                rate: {type: number, description: "speed factor over the recorded timing (0 < rate <= 1000)"}
                loop: {type: boolean}
            example: {"rate": 2, "loop": false}
      responses:
        "202":
          description: playing
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Replay"}
        "422": {$ref: "#/components/responses/Error"}
  /api/replays/poses/stop:
    post:
      tags: [replay]
      summary: Stop playing
      responses:
        "200":
          description: stopped
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Replay"}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: server.api_token; required on mutating requests and /ws when configured
  responses:
    Error:
      description: an error
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error: {type: string}
        detail: {nullable: true}
      example: {"error": "no such recording", "detail": "take-9"}
    Skeleton:
      type: object
      properties:
        type: {type: string, enum: [skeleton]}
        pipeline: {type: string}
        bones:
          type: array
          items:
            type: object
            properties:
              name: {type: string, description: "VRM humanoid bone name"}
              parent: {type: integer, minimum: -1, description: "index of the parent (-1 for the root)"}
              rest: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        topics: {type: array, items: {type: string}}
        quaternion_order: {type: string, enum: [xyzw]}
        frame: {type: string}
    RecordingTopics:
      type: array
      minItems: 1
      items: {type: string, enum: [pose, gesture, motion, imu]}
      example: ["pose", "gesture"]
    RecordingCounts:
      type: object
      description: messages recorded per topic
      properties:
        pose: {type: integer}
        gesture: {type: integer}
        motion: {type: integer}
        imu: {type: integer}
    Replay:
      type: object
      required: [file, frames, playing, played, passes, rate, loop]
      properties:
        file: {type: string}
        frames: {type: integer}
        bones: {type: integer}
        duration_s: {type: number}
        playing: {type: boolean}
        played: {type: integer, description: "frames played in this pass"}
        passes: {type: integer, description: "passes completed"}
        rate: {type: number}
        loop: {type: boolean}
      example: {"file": "var/take-1.ndjson", "frames": 1200, "bones": 19, "duration_s": 11.99, "playing": true, "played": 40, "passes": 0, "rate": 1, "loop": false}
    ImuMessage:
      type: object
      description: a sensor sample (/ws topic imu; sink.recorder topic imu)
      properties:
        type: {type: string, enum: [imu]}
        t: {type: number}
        seq: {type: integer}
        gyro: {type: array, items: {type: number, nullable: true}, minItems: 3, maxItems: 3, description: "rad/s"}
        accel: {type: array, items: {type: number, nullable: true}, minItems: 3, maxItems: 3, description: "m/s^2"}
        mag: {type: array, items: {type: number, nullable: true}, minItems: 3, maxItems: 3, description: "uT; null when absent"}
        temperature: {type: number, nullable: true}
        buttons: {type: integer}
      example: {"type": "imu", "t": 1.25, "seq": 125, "gyro": [0.01, -0.2, 0.03], "accel": [0.1, 9.79, 0.2], "mag": [null, null, null], "temperature": null, "buttons": 1}
    MotionMessage:
      type: object
      description: a fused motion sample (/ws topic motion; sink.recorder topic motion)
      properties:
        type: {type: string, enum: [motion]}
        t: {type: number}
        q: {type: array, items: {type: number}, minItems: 4, maxItems: 4, description: "sensor to earth (ENU), x y z w"}
        euler: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        linear_accel: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        gyro: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        accel: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        gyro_bias: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        buttons: {type: integer}
        rest: {type: boolean}
        mag_disturbed: {type: boolean}
      example: {"type": "motion", "t": 1.25, "q": [0, 0, 0.38, 0.92], "euler": [0, 0, 0.78], "linear_accel": [0.1, 0, 0.02], "gyro": [0.01, -0.2, 0.03], "accel": [0.1, 9.79, 0.2], "gyro_bias": [0, 0, 0], "buttons": 0, "rest": false, "mag_disturbed": false}
    PoseMessage:
      type: object
      properties:
        type: {type: string, enum: [pose]}
        seq: {type: integer}
        t: {type: number, description: "sensor time of the sample that caused the frame, s"}
        root: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        q:
          type: object
          additionalProperties: {type: array, items: {type: number}, minItems: 4, maxItems: 4}
          description: local rotation per bone relative to the T-pose, x y z w
      example: {"type": "pose", "seq": 812, "t": 8.12, "root": [0, 0.95, 0], "q": {"hips": [0, 0, 0, 1]}}
    GestureMessage:
      type: object
      properties:
        type: {type: string, enum: [gesture]}
        event: {type: string, enum: [start, end, partial, recognized, rejected]}
        t: {type: number}
        name: {type: string, nullable: true}
        distance: {type: number, nullable: true}
        threshold: {type: number, nullable: true}
        start_t: {type: number, nullable: true}
        end_t: {type: number, nullable: true}
        progress: {type: number}
        features: {type: object}
        sub_segments: {type: integer}
        candidates: {type: array, items: {type: object}}
    BinaryPose:
      type: string
      format: binary
      description: |
        MPOS, little-endian, 36 + 16 n bytes for n bones: 0 "MPOS"; 4 u16 version 1; 6 u16 n;
        8 u64 seq; 16 f64 t (s); 24 3 x f32 root (m); 36 n x (4 x f32 x y z w) in skeleton order.
    TemplateSummary:
      type: object
      properties:
        name: {type: string}
        threshold: {type: number, nullable: true}
        threshold_rule: {type: string}
        templates: {type: array, items: {type: string}}
        example_count: {type: integer}
        examples: {type: array, items: {type: string}}
        training_distances: {type: array, items: {type: number}}
        adapted_examples: {type: array, items: {type: string}, description: "the examples template adaptation kept from recognitions"}
        example_distances: {type: object, additionalProperties: {type: number}, description: "the training distances by example id: each of the user's own examples to its nearest other template"}
    Example:
      type: object
      description: raw samples (cut and featurised like the live stream) or features already made
      properties:
        samples: {type: array, items: {type: object}}
        features: {type: array, items: {type: array, items: {type: number}}}
        t: {type: array, items: {type: number}}
        id: {type: string}
    Clip:
      type: object
      properties:
        name: {type: string}
        origin: {type: string, enum: [folder, uploaded]}
        profile: {type: string}
        source_joints: {type: integer}
        frames: {type: integer}
        frame_time: {type: number}
        duration: {type: number}
    Mapping:
      type: object
      description: a gesture-to-motion mapping (docs/synthesizer.md lists the fields and defaults)
      properties:
        id: {type: string}
        gesture: {type: string}
        clip: {type: string}
