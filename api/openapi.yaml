openapi: 3.0.3
info:
  title: Marionette
  version: "1.0"
  description: |
    The network API of the Marionette daemon (`marionette serve`): the daemon's own resources,
    the resources its stages serve (recognizer templates and recordings, synthesizer clips and
    mappings and the pose reset, recordings of sink.recorder, the pose replay of
    sensor.pose_replay) and the WebSocket stream `/ws`. The daemon serves this document at `GET
    /api/openapi.yaml`. Bodies are JSON unless said otherwise. Errors are `{"error": "...", "detail": ...}`. When `server.api_token`
    is set, every mutating request and `/ws` need it (`Authorization: Bearer <token>`; `/ws` also
    takes `?token=`). Every request passes a Host check (403 `host not allowed`), every mutating
    request and upgrade an Origin check (403 `origin not allowed`); JSON bodies need
    `application/json` (415) and nest at most 64 levels (400); see docs/api.md, "Security". A
    stage's resources exist only while a stage that serves them is in the pipeline; `GET
    /api/routes` lists what a running daemon serves. Every stage route is also served under its
    stage instance's own prefix, `/api/pipelines/{pipeline}/stages/{id}/...` (`/api/templates` of
    the stage `recognizer` is `/api/pipelines/default/stages/recognizer/templates`); its plain
    pattern is the first instance's. The served document lists those too. docs/api.md is the
    prose version of this file. The messages of the stream are in components.schemas
    (SkeletonMessage, PoseMessage, GestureMessage, MotionMessage, ImuMessage, BinaryPose); a pose
    recording holds the same messages, one per line.
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
tags:
  - name: daemon
    description: served by the daemon itself, whatever its pipeline
  - name: fusion
    description: served by fusion.complementary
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
      operationId: getHealth
      tags: [daemon]
      summary: Liveness and the state of each pipeline
      responses:
        "200":
          description: ok, or degraded when a pipeline is not running or a stage reports a fault
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
              example: {"status": "ok", "version": "0.1.0", "uptime_s": 12.5, "pipelines": [{"name": "default", "running": true}], "degraded": [], "auth": {"token_required": false}}
        "403": {$ref: "#/components/responses/Forbidden"}
  /api/plugins:
    get:
      operationId: getPlugins
      tags: [daemon]
      summary: Modules, stage types and configured stages, with the reason of every refusal
      responses:
        "200":
          description: the registry
          content:
            application/json:
              schema:
                type: object
                required: [host_abi, modules, stages, configured]
                properties:
                  host_abi: {$ref: "#/components/schemas/AbiVersion"}
                  modules:
                    type: array
                    items:
                      type: object
                      required: [origin, status, reason]
                      properties:
                        origin: {type: string}
                        shipped: {type: boolean, description: "one of the daemon's own modules (found beside its executable)"}
                        status: {type: string, enum: [ok, not_found, load_failed, missing_entry, incompatible_abi, init_failed, no_factory]}
                        reason: {type: string, nullable: true}
                        name: {type: string}
                        version: {type: string}
                        abi: {$ref: "#/components/schemas/AbiVersion"}
                        stages: {type: array, items: {type: string}}
                  stages:
                    type: array
                    items:
                      type: object
                      required: [id, kind, status]
                      properties:
                        id: {type: string}
                        kind: {type: string, enum: [sensor, fusion, recognizer, synthesizer, sink]}
                        version: {type: string}
                        description: {type: string}
                        status: {type: string, enum: [ok, duplicate, overridden, bad_schema], description: "duplicate: another module has the id (a shipped id is kept unless plugin_overrides names it); overridden: a shipped stage replaced as plugin_overrides asks"}
                        reason: {type: string, nullable: true}
                        module: {type: string, description: "the module's origin"}
                        accepts: {type: array, items: {$ref: "#/components/schemas/MessageType"}}
                        emits: {type: array, items: {$ref: "#/components/schemas/MessageType"}}
                        params_schema: {type: object}
                  configured:
                    type: array
                    items:
                      type: object
                      required: [pipeline, id, stage, status, reason]
                      properties:
                        pipeline: {type: string}
                        id: {type: string}
                        stage: {type: string}
                        status: {type: string, enum: [ok, not_found, bad_params, create_failed, start_failed, stopped]}
                        reason: {type: string, nullable: true}
                        module: {type: string, nullable: true, description: "the origin of the module that has the stage type"}
        "403": {$ref: "#/components/responses/Forbidden"}
  /api/pipeline:
    get:
      operationId: getPipeline
      tags: [daemon]
      summary: One pipeline's stages with their effective params, counters, rates and gauges
      parameters:
        - {name: name, in: query, required: false, schema: {type: string}, example: default, description: "pipeline name (default the first)"}
      responses:
        "200":
          description: the pipeline
          content:
            application/json:
              schema:
                type: object
                required: [name, running, stages, edges, queue, pipelines]
                properties:
                  name: {type: string}
                  running: {type: boolean}
                  edges:
                    type: array
                    description: the graph as it runs, one edge per pair of live stages that messages flow between
                    items:
                      type: object
                      required: [from, to, types]
                      properties:
                        from: {type: string}
                        to: {type: string}
                        types: {type: array, items: {$ref: "#/components/schemas/MessageType"}}
                  stages:
                    type: array
                    items: {$ref: "#/components/schemas/PipelineStage"}
                  queue:
                    type: object
                    properties:
                      pending: {type: integer}
                      limit: {type: integer}
                      dropped: {type: integer}
                  clients:
                    type: object
                    description: WebSocket clients and frames sent
                    properties:
                      connected: {type: integer}
                      connected_total: {type: integer}
                      frames_sent: {type: integer}
                      poses_replaced: {type: integer, description: "poses a slow client skipped because a newer one came (summed over clients)"}
                      poses_coalesced: {type: integer, description: "poses replaced by a newer one before the stream's fan-out took them (skipped by every client)"}
                      queue_dropped: {type: integer}
                      stalled_closed: {type: integer}
                  rest_queue:
                    type: object
                    description: REST requests waiting for the pipeline's thread
                    properties:
                      pending: {type: integer}
                      limit: {type: integer}
                      refused: {type: integer}
                      abandoned: {type: integer, description: "skipped: the client hung up before its turn"}
                  pipelines: {type: array, items: {type: string}}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
  /api/pipeline/stages/{id}:
    put:
      operationId: replaceStage
      tags: [daemon]
      summary: Replace a stage's params (and type) while the pipeline runs
      description: >-
        Creates the stage anew with these params, checked by its type's schema (defaults filled
        in, relative paths against the config file's folder), and swaps it in between two samples:
        the other stages keep their state, and /ws clients stay connected. `stage` may name
        another type of the same kind (the demo's sensor.replay becomes sensor.tcp); omitted, the
        type stays. A sensor's old instance stops before the new one starts (they may want the
        same port); if the new one cannot start, the old one is set up again and the answer is 409.
        The edit is kept in the data dir's overlay.json before the answer, and applies at every
        start until it is undone (DELETE /api/pipeline/stages/{id}/overlay).
      parameters:
        - {name: id, in: path, required: true, schema: {type: string}, example: sensor, description: "the stage's id in the pipeline"}
        - {name: pipeline, in: query, required: false, schema: {type: string}, example: default, description: "pipeline name (default the first)"}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [params]
              properties:
                stage: {type: string, description: "a stage type of the same kind (GET /api/plugins); default the current one"}
                params: {type: object, description: "the whole params object (it replaces the current one)"}
            example: {"stage": "sensor.tcp", "params": {"listen": "127.0.0.1:9000", "format": "csv"}}
      responses:
        "200":
          description: the stage as it now runs
          content:
            application/json:
              schema:
                type: object
                required: [pipeline, stage]
                properties:
                  pipeline: {type: string}
                  stage: {$ref: "#/components/schemas/PipelineStage"}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "409":
          description: "`wrong kind of stage`, or `stage not replaced` (it could not start, or it serves other REST routes than the running one: those are set up at start-up)"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Error"}
              example: {"error": "stage not replaced", "detail": "start failed: cannot listen on 127.0.0.1:9000: Address already in use"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422":
          description: "`invalid params` with the field and the reason, or `unknown stage type`"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Error"}
              example: {"error": "invalid params", "detail": {"field": "params.format", "reason": "must be one of \"csv\", \"json\", \"binary\", got \"cvs\""}}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /api/pipeline/stages/{id}/overlay:
    delete:
      operationId: undoStageEdit
      tags: [daemon]
      summary: Undo a stage's runtime edit, back to the config file's stage and params
      parameters:
        - {name: id, in: path, required: true, schema: {type: string}, example: sensor}
        - {name: pipeline, in: query, required: false, schema: {type: string}, example: default}
      responses:
        "200":
          description: the stage as it now runs
          content:
            application/json:
              schema:
                type: object
                required: [pipeline, stage]
                properties:
                  pipeline: {type: string}
                  stage: {$ref: "#/components/schemas/PipelineStage"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /api/pipeline/overlay:
    get:
      operationId: getPipelineOverlay
      tags: [daemon]
      summary: The runtime edits kept over the config file
      responses:
        "200":
          description: the overlay, as overlay.json holds it
          content:
            application/json:
              schema:
                type: object
                required: [format, pipelines]
                properties:
                  format: {type: string, enum: [marionette.overlay/1]}
                  pipelines:
                    type: object
                    description: pipeline name, then stage id, to the edit
                    additionalProperties:
                      type: object
                      additionalProperties:
                        type: object
                        required: [stage, params, changed]
                        properties:
                          stage: {type: string}
                          params: {type: object}
                          changed: {type: string}
              example: {"format": "marionette.overlay/1", "pipelines": {"default": {"sensor": {"stage": "sensor.tcp", "params": {"listen": "127.0.0.1:9000"}, "changed": "2026-12-22T10:00:00Z"}}}}
        "403": {$ref: "#/components/responses/Forbidden"}
    delete:
      operationId: undoPipelineEdits
      tags: [daemon]
      summary: Undo every runtime edit of a pipeline
      parameters:
        - {name: pipeline, in: query, required: false, schema: {type: string}, example: default}
      responses:
        "200":
          description: the stages put back
          content:
            application/json:
              schema:
                type: object
                required: [pipeline, restored]
                properties:
                  pipeline: {type: string}
                  restored: {type: array, items: {type: string}}
              example: {"pipeline": "default", "restored": ["sensor"]}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /api/sensor:
    get:
      operationId: getSensorView
      tags: [daemon]
      summary: The live sensor view - rate, drops, norms and checks of a sensor stage's raw samples
      parameters:
        - {name: pipeline, in: query, required: false, schema: {type: string}, example: default, description: "pipeline name (default the first)"}
        - {name: stage, in: query, required: false, schema: {type: string}, example: sensor, description: "a sensor stage's id (default the first)"}
      responses:
        "200":
          description: the report
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SensorReport"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /api/serial-ports:
    get:
      operationId: listSerialPorts
      tags: [daemon]
      summary: The serial devices a sensor may be on (USB serial, Bluetooth serial), with their stable names
      responses:
        "200":
          description: the devices present, sorted by path
          content:
            application/json:
              schema:
                type: object
                required: [ports]
                properties:
                  ports:
                    type: array
                    items:
                      type: object
                      required: [path, name, by_id]
                      properties:
                        path: {type: string}
                        name: {type: string}
                        by_id: {type: string, nullable: true, description: "the /dev/serial/by-id link: the name that survives re-plugging"}
              example: {"ports": [{"path": "/dev/ttyUSB0", "name": "ttyUSB0", "by_id": "/dev/serial/by-id/usb-FTDI_FT232R_USB_UART_A10K1ABC-if00-port0"}]}
        "403": {$ref: "#/components/responses/Forbidden"}
  /api/skeleton:
    get:
      operationId: getSkeleton
      tags: [daemon]
      summary: The avatar skeleton of a pipeline, as the stream's skeleton message (without a connection's topics)
      parameters:
        - {name: pipeline, in: query, required: false, schema: {type: string}, example: default}
      responses:
        "200":
          description: bones in skeleton order (the order of binary pose frames)
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SkeletonMessage"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
  /api/routes:
    get:
      operationId: listRoutes
      tags: [daemon]
      summary: Every REST route the daemon serves (its own and its stages')
      responses:
        "200":
          description: the route table
          content:
            application/json:
              schema:
                type: object
                required: [routes]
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
                        stage: {type: string, nullable: true, description: "pipeline/stage id of the stage instance that serves it; null for the daemon's own"}
              example: {"routes": [{"method": "GET", "pattern": "/api/health", "mutating": false, "consumes": null, "stage": null},
                                   {"method": "GET", "pattern": "/api/pipelines/default/stages/recognizer/templates", "mutating": false, "consumes": null, "stage": "default/recognizer"}]}
        "403": {$ref: "#/components/responses/Forbidden"}
  /api/openapi.yaml:
    get:
      operationId: getOpenApiDocument
      tags: [daemon]
      summary: This document, with the routes of the stages that run
      description: >-
        The document built into the daemon, plus every route of every running stage instance: at
        its own pattern (when this document does not already have it) and under the instance's
        prefix, /api/pipelines/{pipeline}/stages/{id}/..., as the stage's module describes it
        (marionette.openapi/1) or with a generated entry.
      responses:
        "200":
          description: the OpenAPI 3 document
          content:
            application/yaml:
              schema: {type: string}
        "403": {$ref: "#/components/responses/Forbidden"}
  /metrics:
    get:
      operationId: getMetrics
      tags: [daemon]
      summary: Prometheus text format
      responses:
        "200":
          description: per-stage counters, WebSocket clients, frames sent and dropped, HTTP counters
          content:
            text/plain:
              schema: {type: string}
        "403": {$ref: "#/components/responses/Forbidden"}
  /ws:
    get:
      operationId: openStream
      tags: [daemon]
      summary: The stream (WebSocket upgrade)
      description: |
        After the upgrade the server sends a `skeleton` text message (SkeletonMessage, with
        `pipeline` and `topics`), then `pose` frames (PoseMessage; one per sensor sample and on the
        idle timer) and `gesture` events (GestureMessage), plus `motion` (MotionMessage) and `imu`
        (ImuMessage) when subscribed, and once a second `sensor` (SensorMessage: the live sensor
        view of GET /api/sensor). With `encoding=binary`, pose frames are binary messages in the
        MPOS layout (BinaryPose); every other message stays JSON text. Clients may send
        `{"type": "subscribe", "topics": [...]}` (reply `subscribed`) and `{"type": "ping", "t": T}`
        (reply `pong`); anything else is answered with an `error` message. A slow client keeps
        only the newest pose waiting.
      parameters:
        - {name: topics, in: query, required: false, schema: {type: string, default: "pose,gesture"}, example: "pose,gesture,motion,imu", description: "comma list of pose, gesture, motion, imu, sensor"}
        - {name: pipeline, in: query, required: false, schema: {type: string}, example: default}
        - {name: encoding, in: query, required: false, schema: {type: string, enum: [json, binary], default: json}, example: json, description: "how pose frames travel"}
        - {name: token, in: query, required: false, schema: {type: string}, description: "server.api_token, for browsers (which cannot set headers on a WebSocket)"}
      responses:
        "101":
          description: switched to WebSocket; the messages are described by SkeletonMessage, PoseMessage, GestureMessage, MotionMessage, ImuMessage, SensorMessage and BinaryPose
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "426":
          description: a request without `Upgrade` (curl, a browser tab); the answer carries `Upgrade` websocket
          headers:
            Upgrade: {schema: {type: string, enum: [websocket]}}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Error"}
              example: {"error": "WebSocket upgrade required", "detail": "/ws is a WebSocket: connect with a WebSocket client (Upgrade: websocket)"}
  /api/calibration:
    get:
      operationId: getCalibration
      tags: [fusion]
      summary: The calibration procedure running, the last result of each, and the calibration in use
      responses:
        "200":
          description: the state of the calibrations
          content:
            application/json:
              schema:
                type: object
                required: [procedure, last, calibration]
                properties:
                  procedure: {$ref: "#/components/schemas/CalibrationProcedure"}
                  last:
                    type: object
                    required: [gyro, mag, accel]
                    properties:
                      gyro: {$ref: "#/components/schemas/CalibrationResult"}
                      mag: {$ref: "#/components/schemas/CalibrationResult"}
                      accel: {$ref: "#/components/schemas/CalibrationResult"}
                  calibration: {type: object, description: "the fusion stage's params.calibration as it runs"}
              example: {"procedure": null, "last": {"gyro": null, "mag": {"kind": "mag", "ok": true, "reason": "", "applied": true, "calibration": {"mag_offset": [12.0, -30.0, 8.0], "mag_matrix": [[0.91, -0.05, 0.0], [-0.05, 1.11, -0.02], [0.0, -0.02, 1.0]]}, "quality": {"field_ut": 46.3, "residual": 0.0072, "coverage": 0.94, "axis_ratio": 1.26, "samples": 1344, "ellipsoid": true}}, "accel": null}, "calibration": {"gyro_offset": [0, 0, 0], "mag_offset": [12.0, -30.0, 8.0]}}
        "403": {$ref: "#/components/responses/Forbidden"}
  /api/calibration/stop:
    post:
      operationId: stopCalibration
      tags: [fusion]
      summary: Finish the running procedure now (the magnetometer's fits what it has; the others are cancelled)
      responses:
        "200":
          description: the result (applied when it succeeded), or the procedure cancelled
          content:
            application/json:
              schema:
                oneOf:
                  - type: object
                    required: [result]
                    properties:
                      result: {$ref: "#/components/schemas/CalibrationResult"}
                  - type: object
                    required: [cancelled]
                    properties:
                      cancelled: {type: string, enum: [gyro, mag, accel]}
              example: {"cancelled": "accel"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
  /api/calibration/{kind}:
    post:
      operationId: startCalibration
      tags: [fusion]
      summary: Start a calibration procedure on the live raw samples
      description: >-
        gyro: hold the sensor still; the offset is the mean over `seconds` of continuous rest
        (motion starts the count again), referred to the sensor's temperature when it sends one.
        mag: turn the sensor slowly through every orientation; the ellipsoid fit runs when 90 % of
        the sphere's bins hold a reading (or at POST /api/calibration/stop), and is refused with the
        reason when the coverage, the residual or the field strength is poor. accel: hold the
        sensor still with each face down in turn (six poses). A result that succeeds is applied at
        once, without losing the orientation, and kept in the runtime overlay.
      parameters:
        - {name: kind, in: path, required: true, schema: {type: string, enum: [gyro, mag, accel]}, example: gyro}
      requestBody:
        required: false
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                seconds: {type: number, minimum: 0.5, maximum: 60, default: 3, description: "gyro only: still time to average"}
            example: {"seconds": 3}
      responses:
        "202":
          description: started
          content:
            application/json:
              schema:
                type: object
                required: [procedure]
                properties:
                  procedure: {$ref: "#/components/schemas/CalibrationProcedure"}
              example: {"procedure": {"kind": "gyro", "state": "waiting_for_rest", "progress": 0, "message": "hold the sensor still"}}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
    delete:
      operationId: resetCalibration
      tags: [fusion]
      summary: That part of the calibration back to none (zero offsets, identity matrix), kept in the overlay
      parameters:
        - {name: kind, in: path, required: true, schema: {type: string, enum: [gyro, mag, accel]}, example: mag}
      responses:
        "200":
          description: the calibration now in use
          content:
            application/json:
              schema:
                type: object
                required: [calibration]
                properties:
                  calibration: {type: object}
              example: {"calibration": {"mag_offset": [0, 0, 0], "mag_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/templates:
    get:
      operationId: listTemplates
      tags: [recognizer]
      summary: Gesture classes, or with export=1 the whole template set
      parameters:
        - {name: export, in: query, required: false, schema: {type: string, enum: ["1"]}, example: "1"}
      responses:
        "200":
          description: the classes; with export=1 the whole set, which POST /api/templates imports
          content:
            application/json:
              schema:
                oneOf:
                  - {$ref: "#/components/schemas/TemplateList"}
                  - {$ref: "#/components/schemas/TemplateExport"}
        "403": {$ref: "#/components/responses/Forbidden"}
    post:
      operationId: addTemplates
      tags: [recognizer]
      summary: Add a class from examples, or import an export ({"classes", "replace"})
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              properties:
                name: {type: string, pattern: "^[A-Za-z0-9._-]{1,64}$"}
                examples: {type: array, items: {$ref: "#/components/schemas/Example"}}
                threshold: {type: number}
                classes: {type: array, items: {type: object}, description: "the classes of an export"}
                replace: {type: boolean, description: "an import replaces classes of the same name"}
            examples:
              class:
                value: {"name": "wave", "examples": [{"id": "wave-1", "features": [[0, 0, 0, 0, 0, 0, 0, 0, 1], [0.1, 0, 0, 0, 0, 0, 0, 0, 1], [0.2, 0.1, 0, 0, 0, 0, 0, 0, 1], [0.3, 0.2, 0, 0, 0, 0, 0, 0, 1]]}]}
              import:
                value: {"classes": [{"name": "circle", "examples": [{"features": [[0, 0, 0, 0, 0, 0, 0, 1, 0], [0, 0.1, 0, 0, 0, 0, 0, 1, 0], [0, 0.2, 0.1, 0, 0, 0, 0, 1, 0]]}]}], "replace": false}
      responses:
        "201":
          description: the class summary, or {imported, classes} for an import
          content:
            application/json:
              schema:
                oneOf:
                  - {$ref: "#/components/schemas/TemplateSummary"}
                  - {$ref: "#/components/schemas/TemplateImport"}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /api/templates/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}, example: digit0}
    get:
      operationId: getTemplate
      tags: [recognizer]
      summary: One class with its examples' data
      responses:
        "200":
          description: the class
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TemplateClass"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
    put:
      operationId: updateTemplate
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
            example: {"threshold": 2.5}
      responses:
        "200":
          description: the class summary
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TemplateSummary"}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
    delete:
      operationId: deleteTemplate
      tags: [recognizer]
      summary: Remove a class
      responses:
        "200":
          description: removed
          content:
            application/json:
              schema:
                type: object
                required: [deleted]
                properties:
                  deleted: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
  /api/templates/{name}/examples:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}, example: digit0}
    post:
      operationId: addTemplateExample
      tags: [recognizer]
      summary: Add one example to a class (only that class is retrained)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Example"}
            example: {"id": "wave-2", "features": [[0, 0, 0, 0, 0, 0, 0, 0, 1], [0.1, 0.1, 0, 0, 0, 0, 0, 0, 1], [0.2, 0.1, 0, 0, 0, 0, 0, 0, 1]]}
      responses:
        "201":
          description: the class summary
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TemplateSummary"}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/recordings:
    post:
      operationId: startExampleRecording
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
            example: {"template": "wave", "mode": "manual"}
      responses:
        "202":
          description: recording
          content:
            application/json:
              schema:
                type: object
                required: [recording]
                properties:
                  recording:
                    type: object
                    required: [template, mode]
                    properties:
                      template: {type: string}
                      mode: {type: string, enum: [next, manual]}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/recordings/stop:
    post:
      operationId: stopExampleRecording
      tags: [recognizer]
      summary: Stop the example capture (a body, which is not needed, must be JSON)
      responses:
        "200":
          description: stopped (mode next); the example is null
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ExampleRecordingStopped"}
        "201":
          description: stopped and the example added to the class (mode manual)
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ExampleRecordingStopped"}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/pose/reset:
    post:
      operationId: resetPose
      tags: [synthesizer]
      summary: Re-centre puppetry on the hand as it is now
      description: >-
        "heading" takes the hand's turn about the vertical as the new zero, so the avatar's arm
        faces forward again and keeps its tilt; "full" takes the whole hand orientation as the
        reference pose. The avatar moves to the new reference over the stage's reset_blend
        (0.3 s by default), from the next sample on. The sensor's second button does a heading
        reset too.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                mode: {type: string, enum: [heading, full], default: heading}
            example: {"mode": "heading"}
      responses:
        "200":
          description: the reset is under way
          content:
            application/json:
              schema:
                type: object
                required: [mode, blend_s]
                properties:
                  mode: {type: string, enum: [heading, full]}
                  blend_s: {type: number, description: "seconds of sensor time to the new reference"}
              example: {"mode": "heading", "blend_s": 0.3}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/clips:
    get:
      operationId: listClips
      tags: [synthesizer]
      summary: The motion database
      responses:
        "200":
          description: "{\"clips\": [clip]}"
          content:
            application/json:
              schema:
                type: object
                required: [clips]
                properties:
                  clips: {type: array, items: {$ref: "#/components/schemas/Clip"}}
        "403": {$ref: "#/components/responses/Forbidden"}
    post:
      operationId: uploadClip
      tags: [synthesizer]
      summary: Upload a BVH clip (retargeted onto the avatar once)
      parameters:
        - {name: name, in: query, required: true, schema: {type: string, pattern: "^[A-Za-z0-9_-]{1,64}$"}, example: my-walk}
        - {name: replace, in: query, required: false, schema: {type: string, enum: ["true"]}}
      requestBody:
        required: true
        content:
          text/plain:
            schema: {type: string, description: "BVH text (any media type)"}
      responses:
        "200":
          description: the replaced clip
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Clip"}
        "201":
          description: the new clip
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Clip"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/clips/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}, example: kick}
    get:
      operationId: getClip
      tags: [synthesizer]
      summary: One clip; with format=bvh the retargeted clip as BVH
      parameters:
        - {name: format, in: query, required: false, schema: {type: string, enum: [bvh]}, example: bvh}
      responses:
        "200":
          description: the clip
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Clip"}
            text/plain:
              schema: {type: string, description: "BVH"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
    delete:
      operationId: deleteClip
      tags: [synthesizer]
      summary: Remove an uploaded clip
      responses:
        "204": {description: "removed"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
  /api/mappings:
    get:
      operationId: listMappings
      tags: [synthesizer]
      summary: Gesture-to-motion mappings
      responses:
        "200":
          description: "{\"mappings\": [mapping], \"groups\": {group: [bone]}}"
          content:
            application/json:
              schema:
                type: object
                required: [mappings, groups]
                properties:
                  mappings: {type: array, items: {$ref: "#/components/schemas/StoredMapping"}}
                  groups:
                    type: object
                    description: the joint groups a mapping's joints may name, with their bones
                    additionalProperties: {type: array, items: {type: string}}
        "403": {$ref: "#/components/responses/Forbidden"}
    post:
      operationId: addMapping
      tags: [synthesizer]
      summary: Add a mapping (id m1, m2, ... when not given)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Mapping"}
            example: {"id": "wave-walk", "gesture": "wave", "clip": "walk", "joints": ["leftArm"]}
      responses:
        "201":
          description: the stored mapping
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredMapping"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/mappings/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}, example: digit0-kick}
    get:
      operationId: getMapping
      tags: [synthesizer]
      summary: One mapping
      responses:
        "200":
          description: the mapping
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredMapping"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
    put:
      operationId: replaceMapping
      tags: [synthesizer]
      summary: Replace a mapping (an id in the body must match the path)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Mapping"}
            example: {"gesture": "wave", "clip": "walk", "joints": ["leftArm", "rightArm"], "alpha": 0.3}
      responses:
        "200":
          description: the stored mapping
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StoredMapping"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
    delete:
      operationId: deleteMapping
      tags: [synthesizer]
      summary: Remove a mapping
      responses:
        "204": {description: "removed"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
  /api/recordings/poses:
    get:
      operationId: listPoseRecordings
      tags: [recorder]
      summary: Saved pose recordings and the one in progress
      responses:
        "200":
          description: the recordings
          content:
            application/json:
              schema:
                type: object
                required: [recordings, recording]
                properties:
                  recordings:
                    type: array
                    items:
                      type: object
                      required: [name, bytes, files]
                      properties:
                        name: {type: string}
                        bytes: {type: integer}
                        files: {type: array, items: {type: string}}
                  recording:
                    type: object
                    nullable: true
                    description: the recording in progress
                    required: [name, frames, topics, messages]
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
        "403": {$ref: "#/components/responses/Forbidden"}
    post:
      operationId: startPoseRecording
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
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/recordings/poses/stop:
    post:
      operationId: stopPoseRecording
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
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "409": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
  /api/recordings/poses/{file}:
    parameters:
      - {name: file, in: path, required: true, schema: {type: string}, example: take-1.ndjson, description: "<name>.ndjson (raw) or <name>.bvh (export)"}
    get:
      operationId: getPoseRecording
      tags: [recorder]
      summary: A recording, raw or as BVH
      responses:
        "200":
          description: |
            NDJSON: the skeleton message (when the recording holds poses), then one message per
            line in arrival order, each with its `type` (pose, gesture, motion, imu; the /ws
            messages, numbers at full precision); the schema is that of one line. Or the poses as
            a BVH file
          content:
            application/x-ndjson:
              schema: {$ref: "#/components/schemas/StreamMessage"}
            text/plain:
              schema: {type: string, description: "BVH"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /api/replays/poses:
    get:
      operationId: getPoseReplay
      tags: [replay]
      summary: The pose recording sensor.pose_replay plays, and where the replay is
      responses:
        "200":
          description: the replay
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Replay"}
        "403": {$ref: "#/components/responses/Forbidden"}
  /api/replays/poses/start:
    post:
      operationId: startPoseReplay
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
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Error"}
  /api/replays/poses/stop:
    post:
      operationId: stopPoseReplay
      tags: [replay]
      summary: Stop playing
      responses:
        "200":
          description: stopped
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Replay"}
        "400": {$ref: "#/components/responses/BadJson"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: server.api_token; required on mutating requests and /ws when configured
  responses:
    Error:
      description: an error (`error` says which, `detail` what was refused)
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    BadJson:
      description: a body that is not JSON (`invalid JSON`, also a number too large for a double) or nests deeper than 64 levels (`JSON nested too deeply`)
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
          example: {"error": "JSON nested too deeply", "detail": "the limit is 64 levels of arrays and objects"}
    Unauthorized:
      description: "`missing or wrong API token`: server.api_token is set and the request does not carry it"
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
          example: {"error": "missing or wrong API token", "detail": "send Authorization: Bearer <server.api_token>"}
    Forbidden:
      description: a foreign Host (`host not allowed`, any request) or Origin (`origin not allowed`, writes and /ws)
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
          example: {"error": "origin not allowed", "detail": "origin \"https://example.com\" may not call this daemon: add it to server.allowed_origins"}
    UnsupportedMediaType:
      description: "`unsupported content type`: a body that is not application/json"
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
          example: {"error": "unsupported content type", "detail": "send Content-Type: application/json"}
  schemas:
    PipelineStage:
      type: object
      required: [id, stage, status, counters]
      properties:
        id: {type: string}
        stage: {type: string}
        kind: {type: string, nullable: true, description: "sensor, fusion, recognizer, synthesizer or sink; null when the stage type is unknown"}
        version: {type: string}
        status: {type: string, enum: [ok, not_found, bad_params, create_failed, start_failed, stopped]}
        reason: {type: string, nullable: true}
        required: {type: boolean}
        inputs: {type: array, nullable: true, items: {type: string}, description: "the earlier stages it takes input from; null = every earlier stage"}
        params: {type: object, description: "effective: defaults filled in, relative paths resolved against the config file's folder"}
        counters:
          type: object
          properties:
            received: {type: integer}
            emitted: {type: integer}
            dropped: {type: integer}
            errors: {type: integer}
        rates: {type: object, additionalProperties: {type: number}}
        details: {type: object, description: "named counters per reason, e.g. dropped.malformed"}
        gauges: {type: object, additionalProperties: {type: number}}
        last_error: {type: string, nullable: true}
        health:
          type: object
          description: whether the stage can do its work (GET /api/health lists the degraded ones)
          required: [state, reason]
          properties:
            state: {type: string, enum: [ok, degraded]}
            reason: {type: string, nullable: true}
        sources: {$ref: "#/components/schemas/StageSources"}
    StageSources:
      type: object
      description: where the stage's type and each of its params come from
      required: [source, params]
      properties:
        source: {type: string, enum: [file, overlay], description: "overlay: edited at runtime (PUT /api/pipeline/stages/{id}), kept in the data dir's overlay.json"}
        changed: {type: string, description: "when it was edited (UTC, ISO 8601); overlay only"}
        file:
          type: object
          description: the config file's own stage and params (overlay only)
          properties:
            stage: {type: string}
            params: {type: object}
        params: {type: object, description: "the effective params' tree, each leaf file, overlay or default"}
      example: {"source": "overlay", "changed": "2026-12-22T10:00:00Z", "file": {"stage": "sensor.replay", "params": {"file": "../data/demo/digits-replay.csv", "loop": true}}, "params": {"listen": "overlay", "format": "overlay", "timeout_s": "default"}}
    CalibrationProcedure:
      type: object
      nullable: true
      description: the procedure running (null when none)
      required: [kind, state, progress, message]
      properties:
        kind: {type: string, enum: [gyro, mag, accel]}
        state: {type: string, enum: [waiting_for_rest, collecting, done, failed]}
        progress: {type: number, minimum: 0, maximum: 1}
        message: {type: string, description: "what the user should do"}
        coverage: {type: number, description: "mag: fraction of the sphere's bins holding a reading"}
        bins: {type: array, items: {type: integer}, description: "mag: readings per bin"}
        bin_directions: {type: array, items: {type: array, items: {type: number}, minItems: 3, maxItems: 3}, description: "mag: unit vector of each bin's middle"}
        samples: {type: integer, description: "mag: readings kept"}
        poses: {type: object, additionalProperties: {type: boolean}, description: "accel: +x, -x, +y, -y, +z, -z captured"}
    CalibrationResult:
      type: object
      nullable: true
      required: [kind, ok, reason, applied, quality]
      properties:
        kind: {type: string, enum: [gyro, mag, accel]}
        ok: {type: boolean}
        reason: {type: string, description: "why it was refused or not applied; empty when ok"}
        applied: {type: boolean, description: "put into the fusion stage's calibration and kept"}
        calibration: {type: object, description: "the params.calibration fields it set (only when ok)"}
        quality: {type: object, description: "gyro: noise_sd, temperature_c, seconds, samples, restarts; mag: field_ut, residual, coverage, axis_ratio, samples, ellipsoid; accel: residual, gravity, missing, poses"}
    Error:
      type: object
      required: [error, detail]
      properties:
        error: {type: string}
        detail:
          description: what was refused (often its name), an object for some errors (invalid BVH gives {line, message}), or null
          oneOf:
            - {type: string, nullable: true}
            - {type: object}
      example: {"error": "no such recording", "detail": "take-9"}
    MessageType:
      type: string
      description: a kind of message stages exchange (plugin.h's mar_message_type)
      enum: [imu, motion, gesture, pose]
    AbiVersion:
      type: object
      required: [major, minor]
      properties:
        major: {type: integer}
        minor: {type: integer}
      example: {"major": 1, "minor": 1}
    Health:
      type: object
      required: [status, version, uptime_s, pipelines, degraded, auth]
      properties:
        status: {type: string, enum: [ok, degraded], description: "degraded when `degraded` is not empty or a pipeline is not running"}
        version: {type: string}
        uptime_s: {type: number}
        auth:
          type: object
          required: [token_required]
          properties:
            token_required: {type: boolean, description: "server.api_token is set: writes and /ws need it"}
        pipelines:
          type: array
          items:
            type: object
            required: [name, running]
            properties:
              name: {type: string}
              running: {type: boolean}
        degraded:
          type: array
          description: the stages that report a fault; empty when all is well
          items:
            type: object
            required: [pipeline, stage, reason]
            properties:
              pipeline: {type: string}
              stage: {type: string, description: "the stage's id in the pipeline"}
              reason: {type: string}
    Skeleton:
      type: object
      description: a skeleton message as a pose recording holds it (first, when it holds poses; a recording names no pipeline)
      required: [type, bones, quaternion_order, frame]
      properties:
        type: {type: string, enum: [skeleton]}
        pipeline: {type: string}
        bones:
          type: array
          items:
            type: object
            required: [name, parent, rest]
            properties:
              name: {type: string, description: "VRM humanoid bone name"}
              parent: {type: integer, minimum: -1, description: "index of the parent (-1 for the root)"}
              rest: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        topics: {type: array, items: {type: string, enum: [pose, gesture, motion, imu, sensor]}, description: "the WebSocket client's subscription (/ws only)"}
        quaternion_order: {type: string, enum: [xyzw]}
        frame: {type: string}
    SkeletonMessage:
      description: the first message of the stream, and GET /api/skeleton's body
      allOf:
        - {$ref: "#/components/schemas/Skeleton"}
        - {required: [pipeline]}
    SensorReport:
      type: object
      description: >-
        The live sensor view of a sensor stage, from its raw samples: the rate measured, the drops
        by reason, the norms, and plain checks with what to do. Values not measured yet are null;
        a check is `unknown` until the samples tell (its message says what to do so they can).
      required: [pipeline, stage, stage_type, status, dropped, samples, rate, norms, at_rest, checks]
      properties:
        pipeline: {type: string}
        stage: {type: string}
        stage_type: {type: string}
        status: {type: string}
        dropped: {type: object, additionalProperties: {type: integer}, description: "samples the stage dropped, per reason (malformed, not_finite, out_of_range, ...)"}
        samples: {type: integer}
        seconds: {type: number, nullable: true, description: "sensor time covered"}
        rate:
          type: object
          properties:
            hz: {type: number, nullable: true, description: "from the samples' own times, last seconds"}
            host_hz: {type: number, nullable: true, description: "from their arrival times"}
            interval_ms:
              type: object
              properties:
                mean: {type: number, nullable: true}
                p50: {type: number, nullable: true}
                p99: {type: number, nullable: true}
                max: {type: number, nullable: true}
            jitter: {type: number, nullable: true, description: "coefficient of variation of the intervals"}
            gaps: {type: integer, nullable: true}
            stale_s: {type: number, nullable: true, description: "since the last sample arrived"}
        norms:
          type: object
          properties:
            accel_ms2: {type: object, nullable: true}
            gyro_rads: {type: object, nullable: true}
            mag_ut: {type: object, nullable: true, description: "null when the sensor has no magnetometer"}
        at_rest: {type: boolean}
        rest_s: {type: number, nullable: true}
        fit: {type: object, description: "the gyro scale and axes fitted against the accelerometer and magnetometer"}
        checks:
          type: array
          items:
            type: object
            required: [id, status, message, fix]
            properties:
              id: {type: string, enum: [samples, rate, accel_units, gyro_units, axes, mag, temperature]}
              status: {type: string, enum: [ok, warn, fail, unknown]}
              message: {type: string}
              fix: {type: string, description: "what to do; empty when nothing"}
      example: {"pipeline": "default", "stage": "sensor", "stage_type": "sensor.tcp", "status": "ok", "dropped": {"malformed": 0}, "samples": 1800, "seconds": 18.0, "rate": {"hz": 100.0, "host_hz": 100.0, "interval_ms": {"mean": 10.0, "p50": 10.0, "p99": 10.0, "max": 10.0}, "jitter": 0.0, "gaps": 0, "stale_s": 0.01}, "norms": {"accel_ms2": {"now": 9.8, "mean": 9.79, "at_rest": 9.8}, "gyro_rads": {"now": 0.8, "mean": 0.46, "at_rest": 0.01}, "mag_ut": {"now": 46.5, "mean": 46.6, "min": 45.5, "max": 47.5}}, "at_rest": true, "rest_s": 2.4, "checks": [{"id": "gyro_units", "status": "fail", "message": "gyro in deg/s? values 57x too large (scale 0.0175)", "fix": "convert to rad/s (multiply by 0.0174533), or name the columns gx_dps,gy_dps,gz_dps in the CSV header"}]}
    SensorMessage:
      description: the /ws topic sensor, once a second per sensor stage
      allOf:
        - {$ref: "#/components/schemas/SensorReport"}
        - type: object
          required: [type]
          properties:
            type: {type: string, enum: [sensor]}
    StreamMessage:
      description: one message of the stream, as a pose recording holds them
      oneOf:
        - {$ref: "#/components/schemas/Skeleton"}
        - {$ref: "#/components/schemas/PoseMessage"}
        - {$ref: "#/components/schemas/GestureMessage"}
        - {$ref: "#/components/schemas/MotionMessage"}
        - {$ref: "#/components/schemas/ImuMessage"}
        - {$ref: "#/components/schemas/SensorMessage"}
    RecordingTopics:
      type: array
      minItems: 1
      items: {type: string, enum: [pose, gesture, motion, imu]}
      example: ["pose", "gesture"]
    RecordingCounts:
      type: object
      description: messages recorded per topic
      required: [pose, gesture, motion, imu]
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
      required: [type, t, gyro, accel]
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
      required: [type, t, q]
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
      required: [type, seq, t, root, q]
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
      required: [type, event, t]
      properties:
        type: {type: string, enum: [gesture]}
        event: {type: string, enum: [start, end, partial, recognized, rejected]}
        t: {type: number}
        name: {type: string, nullable: true}
        distance: {type: number, nullable: true}
        threshold: {type: number, nullable: true}
        start_t: {type: number, nullable: true}
        end_t: {type: number, nullable: true}
        progress: {type: number, description: "partial events only"}
        features:
          type: object
          properties:
            speed: {type: number, nullable: true}
            duration: {type: number, nullable: true}
            amplitude: {type: number, nullable: true}
            orientation: {type: array, items: {type: number, nullable: true}, minItems: 3, maxItems: 3}
        sub_segments: {type: integer}
        candidates:
          type: array
          items:
            type: object
            properties:
              name: {type: string}
              distance: {type: number, nullable: true}
              threshold: {type: number, nullable: true}
    BinaryPose:
      type: string
      format: binary
      description: |
        MPOS, little-endian, 36 + 16 n bytes for n bones: 0 "MPOS"; 4 u16 version 1; 6 u16 n;
        8 u64 seq; 16 f64 t (s); 24 3 x f32 root (m); 36 n x (4 x f32 x y z w) in skeleton order.
    TemplateSummary:
      type: object
      required: [name, threshold, templates, example_count, examples]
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
    TemplateList:
      type: object
      required: [templates, dims]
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
    TemplateExport:
      type: object
      description: the whole template set (GET /api/templates?export=1), which POST /api/templates imports
      required: [version, dims, classes]
      properties:
        version: {type: integer, enum: [1]}
        dims: {type: integer}
        classes: {type: array, items: {$ref: "#/components/schemas/TemplateClass"}}
    TemplateClass:
      type: object
      description: a class with its examples' data
      required: [name, threshold, templates, examples]
      properties:
        name: {type: string}
        threshold: {type: number, nullable: true}
        threshold_rule: {type: string}
        templates: {type: array, items: {type: string}}
        example_count: {type: integer}
        training_distances: {type: array, items: {type: number}}
        adapted_examples: {type: array, items: {type: string}}
        example_distances: {type: object, additionalProperties: {type: number}}
        examples:
          type: array
          items:
            type: object
            required: [id, features]
            properties:
              id: {type: string}
              features: {type: array, items: {type: array, items: {type: number}}}
              t: {type: array, items: {type: number}}
              duration: {type: number}
              amplitude: {type: number, nullable: true}
              orientation: {type: array, nullable: true, items: {type: number}}
              lead: {type: number, description: "padding before the stroke, s"}
              trail: {type: number, description: "padding after the stroke, s"}
              offset: {type: array, items: {type: number}}
              scale: {type: array, items: {type: number}}
              sub_segments: {type: integer}
              adapted: {type: boolean, description: "present (true) on an example that template adaptation added"}
    TemplateImport:
      type: object
      required: [imported, classes]
      properties:
        imported: {type: integer, description: "classes imported"}
        classes: {type: integer, description: "classes in the set now"}
    Example:
      type: object
      description: raw samples (cut and featurised like the live stream) or features already made
      properties:
        samples: {type: array, items: {type: object}}
        features: {type: array, items: {type: array, items: {type: number}}}
        t: {type: array, items: {type: number}}
        id: {type: string}
    ExampleRecordingStopped:
      type: object
      required: [stopped, example]
      properties:
        stopped: {type: string, description: "the class"}
        example: {type: string, nullable: true, description: "the new example's id (mode manual)"}
    Clip:
      type: object
      required: [name, origin, frames, frame_time, duration]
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
      description: a gesture-to-motion mapping (docs/synthesizer.md lists the fields and defaults); an unknown field is refused (400)
      additionalProperties: false
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9_.-]{0,64}$"}
        mode: {type: string, enum: [gesture, puppetry], default: gesture}
        gesture: {type: string}
        clip: {type: string}
        joints: {type: array, minItems: 1, items: {type: string}, description: "joint groups (GET /api/mappings lists them) or bones"}
        operation: {type: string, enum: [blend, add, tune, transfer], default: blend}
        alpha: {type: number, minimum: 0, maximum: 1, default: 0.5}
        components: {type: integer, minimum: 1, maximum: 64, default: 1}
        modulations:
          type: object
          additionalProperties: false
          properties:
            speed: {type: boolean, default: true}
            amplitude: {type: boolean, default: true}
            duration: {type: boolean, default: false}
            orientation: {type: string, nullable: true, description: "the bone the gesture's orientation turns"}
            orientation_gain: {type: number, minimum: -10, maximum: 10, default: 1}
    StoredMapping:
      description: a mapping as stored, every field filled in
      allOf:
        - {$ref: "#/components/schemas/Mapping"}
        - {required: [id, mode, gesture, clip, joints, operation, alpha, components, modulations]}
