openapi: 3.1.0
info:
  title: Specula render server
  version: "1"
  description: |
    An Embree-accelerated Whitted ray tracer behind HTTP. A client posts a scene document
    (docs/scene-format.md) as a job, follows its progress (polling or server-sent events) and
    fetches the image; or posts it to /v1/render and waits for the image in the response.

    Jobs run on a fixed pool of workers behind a bounded queue: when the queue is full the server
    answers 429 with Retry-After. Finished jobs are kept for --keep-finished seconds (and, with
    --data-dir, survive a restart; a job that was queued or running when the server died comes
    back as failed with reason "interrupted").

    Errors are RFC 9457 problem documents (application/problem+json) whose `type` is one of the
    URIs listed under components.schemas.Problem. A request naming a method a path does not have
    is answered 405 with `Allow`.

    Authentication is optional and set by the operator: a server started with an API token
    (--api-token) needs `Authorization: Bearer <token>` on every /v1 route except this document
    and the scene schema, and answers 401 without it; a server without one needs nothing. /,
    /livez, /healthz, /readyz and /metrics never do.

    The scene format is a JSON Schema (2020-12) of its own, served at /v1/scene.schema.json; the
    request bodies below reference it, with the default limits of `specula serve` on top
    (components.schemas.Scene).

    Requests are framed strictly (RFC 9112): a Content-Length of anything but digits, several
    different Content-Length values, a Transfer-Encoding other than "chunked" or beside a
    Content-Length, and a body on GET, HEAD or OPTIONS are answered 400 invalid-parameter; more
    than 100 header fields, a header line over 8192 bytes or 64 KiB of them 431
    headers-too-large; a request line over 8192 bytes 414 uri-too-long (in both cases the rest
    of the head is not read); a body declared more than 4 MiB over --max-body-bytes 413 at once
    (one less over it is read and dropped, so that the client sees the 413), a chunked body 413
    as soon as it passes the limit. After such an answer the server closes the connection.
    Deadlines hold for a whole phase, not per read: a head not complete 10 s after its first
    byte (--head-timeout-s) is answered 408 request-timeout, a body not complete 60 s after its
    head (--body-timeout-s) ends the connection; a new connection that sends nothing for 5 s,
    and a kept-alive one idle for 2 s, is closed. Pipelined requests are answered in order. At
    most --max-connections connections are served at once; one more gets 503.
servers:
  - url: http://localhost:8080
security:
  - bearer: []
  - {}
tags:
  - name: jobs
  - name: render
  - name: operations
paths:
  /v1/jobs:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    post:
      operationId: submitJob
      tags: [jobs]
      summary: Submit a scene as a render job
      description: |
        Validates the scene (all errors are reported at once, each with its JSON Pointer) and queues
        it. With an Idempotency-Key, a repeat of the same request returns the first job (200) instead
        of rendering again; the same key with a different body is 422.
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          description: >-
            1 to 255 visible ASCII characters. An empty value is the same as none (the server's HTTP
            layer drops empty header fields).
          schema: {type: string, pattern: "^[!-~]{0,255}$"}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Scene"}
      responses:
        "202":
          description: Accepted and queued.
          headers:
            Location: {$ref: "#/components/headers/Location"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
          links:
            GetJob: {operationId: getJob, parameters: {id: "$response.body#/id"}}
            GetJobImage: {operationId: getJobImage, parameters: {id: "$response.body#/id"}}
            StreamJobEvents: {operationId: streamJobEvents, parameters: {id: "$response.body#/id"}}
            CancelJob: {operationId: cancelJob, parameters: {id: "$response.body#/id"}}
            DeleteJob: {operationId: deleteJob, parameters: {id: "$response.body#/id"}}
        "200":
          description: A replay of an earlier request with the same Idempotency-Key.
          headers:
            Location: {$ref: "#/components/headers/Location"}
            Idempotent-Replayed: {schema: {type: string, enum: ["true"]}}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "400": {$ref: "#/components/responses/BadScene"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "422": {$ref: "#/components/responses/Problem"}
        "429": {$ref: "#/components/responses/QueueFull"}
        "503": {$ref: "#/components/responses/ShuttingDown"}
    get:
      operationId: listJobs
      tags: [jobs]
      summary: List the jobs the server holds, oldest first
      parameters:
        - name: state
          in: query
          required: false
          schema: {$ref: "#/components/schemas/JobState"}
      responses:
        "200":
          description: The jobs.
          content:
            application/json:
              schema:
                type: object
                required: [jobs]
                properties:
                  jobs:
                    type: array
                    items: {$ref: "#/components/schemas/JobStatus"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /v1/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/RequestId"
      - $ref: "#/components/parameters/JobId"
    get:
      operationId: getJob
      tags: [jobs]
      summary: The status of a job
      responses:
        "200":
          description: The status.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
    delete:
      operationId: deleteJob
      tags: [jobs]
      summary: Forget a job (canceling it first if it has not finished) and delete its image
      responses:
        "204": {description: Gone.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/jobs/{id}/cancel:
    parameters:
      - $ref: "#/components/parameters/RequestId"
      - $ref: "#/components/parameters/JobId"
    post:
      operationId: cancelJob
      tags: [jobs]
      summary: Cancel a queued or running job
      description: A queued job is canceled at once; a running one stops within one tile of work.
      responses:
        "202":
          description: Cancellation requested; the status says canceled once the job has stopped.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
  /v1/jobs/{id}/image:
    parameters:
      - $ref: "#/components/parameters/RequestId"
      - $ref: "#/components/parameters/JobId"
      - name: partial
        in: query
        required: false
        description: >-
          With 1 or true (any case, or the bare flag `?partial`), a running job answers with the
          image rendered so far (a preview); 0 or false is the default.
        schema: {type: string, pattern: "^(|0|1|[Tt][Rr][Uu][Ee]|[Ff][Aa][Ll][Ss][Ee])$"}
    get:
      operationId: getJobImage
      tags: [jobs]
      summary: The rendered image
      description: |
        PNG (8-bit sRGB after exposure and tone mapping) or EXR (linear half float), as the scene's
        image.format says. A preview may be asked for in either format with Accept.
      responses:
        "200":
          description: The image.
          headers:
            X-Specula-Partial: {description: "true for a preview", schema: {type: string}}
            X-Specula-Progress: {description: "fraction done, for a preview", schema: {type: number}}
          content:
            image/png: {schema: {type: string, format: binary}}
            image/x-exr: {schema: {type: string, format: binary}}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "406": {$ref: "#/components/responses/Problem"}
        "409": {$ref: "#/components/responses/Conflict"}
  /v1/jobs/{id}/events:
    parameters:
      - $ref: "#/components/parameters/RequestId"
      - $ref: "#/components/parameters/JobId"
    get:
      operationId: streamJobEvents
      tags: [jobs]
      summary: Server-sent events of the job's status
      description: |
        `event: status` with a JobStatus document whenever it changes (progress, queue position,
        state), `: keep-alive` comments when idle, and a last `event: done` with the final status,
        after which the server closes the stream.
      responses:
        "200":
          description: The event stream.
          content:
            text/event-stream:
              schema:
                description: One server-sent event (each is validated as parsed from the stream).
                type: object
                required: [event, data]
                properties:
                  event: {type: string, enum: [status, done]}
                  id: {type: string, pattern: "^[0-9]+$"}
                  data:
                    type: string
                    contentMediaType: application/json
                    contentSchema: {$ref: "#/components/schemas/JobStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/render:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    post:
      operationId: renderScene
      tags: [render]
      summary: Render a scene and answer with the image
      description: |
        The job goes through the same queue and limits as POST /v1/jobs and is listed there; the
        response waits for it. Accept chooses the format (image/png or image/x-exr; default the
        scene's image.format). If the client disconnects, the job is canceled.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Scene"}
      responses:
        "200":
          description: The image.
          headers:
            X-Specula-Job-Id: {schema: {type: string}}
            Content-Location: {description: "/v1/jobs/{id}/image", schema: {type: string}}
            X-Specula-Render-Status: {schema: {type: string, enum: [completed, time_limit]}}
            X-Specula-Render-Seconds: {schema: {type: number}}
          content:
            image/png: {schema: {type: string, format: binary}}
            image/x-exr: {schema: {type: string, format: binary}}
        "400": {$ref: "#/components/responses/BadScene"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "406": {$ref: "#/components/responses/Problem"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "429": {$ref: "#/components/responses/QueueFull"}
        "500": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/ShuttingDown"}
  /v1/validate:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    post:
      operationId: validateScene
      tags: [render]
      summary: Check a scene without rendering it
      description: |
        The same checks as POST /v1/render and POST /v1/jobs (content type, body size, every rule of
        the scene format, the server's limits); nothing is queued or rendered.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Scene"}
      responses:
        "204": {description: The scene is valid.}
        "400": {$ref: "#/components/responses/BadScene"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
  /v1/scenes:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: listScenes
      tags: [render]
      summary: The bundled scenes (the *.json files at the top of --assets-dir)
      responses:
        "200":
          description: Their names, sorted.
          content:
            application/json:
              schema:
                type: object
                required: [scenes]
                properties:
                  scenes:
                    type: array
                    items:
                      type: object
                      required: [name, links]
                      properties:
                        name: {type: string, pattern: "^[A-Za-z0-9_-]{1,128}$"}
                        links:
                          type: object
                          properties:
                            self: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /v1/scenes/{name}:
    parameters:
      - $ref: "#/components/parameters/RequestId"
      - name: name
        in: path
        required: true
        schema: {type: string}
    get:
      operationId: getScene
      tags: [render]
      summary: A bundled scene, as its file holds it (its asset paths resolve on this server)
      responses:
        "200":
          description: The scene document.
          content:
            application/json: {schema: {type: object}}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
  /v1/openapi.yaml:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getOpenApiDocument
      tags: [operations]
      summary: This document
      security: []
      responses:
        "200":
          description: This OpenAPI 3.1 document, as YAML.
          content:
            application/yaml: {schema: {type: object}}
  /v1/scene.schema.json:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getSceneSchema
      tags: [operations]
      summary: The JSON Schema (2020-12) of the scene format
      description: |
        api/scene.schema.json: every key, type, range, enum and default of docs/scene-format.md;
        the rules that span several values (names that must exist, non-parallel edges, ...) only
        the loader checks. Editors can validate and complete scenes with it (docs/scene-format.md).
      security: []
      responses:
        "200":
          description: The schema.
          content:
            application/schema+json: {schema: {type: object}}
  /:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getIndex
      tags: [operations]
      summary: The web page for a browser, the links to everything else for anyone else
      description: |
        A request whose Accept names text/html (a browser's) gets the web page: pick or paste a
        scene, see its validation as you type, submit it, watch the job, download its image,
        browse the jobs. Any other gets the JSON index.
      security: []
      responses:
        "200":
          description: The server's name and links, or the page.
          headers:
            Vary: {schema: {type: string, const: Accept}}
          content:
            application/json:
              schema:
                type: object
                required: [name, links]
                properties:
                  name: {type: string, const: specula}
                  links: {type: object, additionalProperties: {type: string}}
            text/html: {schema: {type: string}}
  /ui/app.js:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getUiScript
      tags: [operations]
      summary: The web page's script
      security: []
      responses:
        "200":
          description: JavaScript.
          content:
            text/javascript: {schema: {type: string}}
  /ui/app.css:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getUiStyle
      tags: [operations]
      summary: The web page's style sheet
      security: []
      responses:
        "200":
          description: CSS.
          content:
            text/css: {schema: {type: string}}
  /livez:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getLiveness
      tags: [operations]
      summary: Liveness (the process answers); /healthz answers the same
      security: []
      responses:
        "200":
          description: Alive.
          content:
            application/json:
              schema: {type: object, properties: {status: {type: string, enum: [ok]}}}
  /healthz:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getHealth
      tags: [operations]
      summary: Liveness (the process answers)
      security: []
      responses:
        "200":
          description: Alive.
          content:
            application/json:
              schema: {type: object, properties: {status: {type: string, enum: [ok]}}}
  /readyz:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getReadiness
      tags: [operations]
      summary: Readiness (accepting jobs); 503 while draining after SIGTERM
      security: []
      responses:
        "200":
          description: Ready.
          content:
            application/json:
              schema: {type: object, properties: {status: {type: string, enum: [ready]}}}
        "503": {$ref: "#/components/responses/ShuttingDown"}
  /metrics:
    parameters:
      - $ref: "#/components/parameters/RequestId"
    get:
      operationId: getMetrics
      tags: [operations]
      summary: Prometheus metrics
      description: |
        Gauges: specula_jobs{state}, specula_queue_depth, specula_jobs_running, specula_workers,
        specula_build_info{version,commit,embree_version} (always 1). Counters:
        specula_jobs_finished_total{state}, specula_render_seconds_total, specula_rays_traced_total,
        specula_storage_errors_total, specula_http_requests_total{route,method,status} (route is the
        pattern, e.g. /v1/jobs/{id}). Histograms (seconds): specula_http_request_duration_seconds{route,method}
        and specula_render_duration_seconds. The process: process_cpu_seconds_total,
        process_resident_memory_bytes, process_virtual_memory_bytes, process_open_fds,
        process_max_fds, process_start_time_seconds.
      security: []
      responses:
        "200":
          description: Text exposition format 0.0.4.
          content:
            text/plain: {schema: {type: string}}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    RequestId:
      name: X-Request-Id
      in: header
      required: false
      description: >-
        Names the request in the access log and in problem documents; echoed in the response.
        Without one (or with one that is not 1 to 128 visible ASCII characters) the server makes
        one (32 hex digits).
      schema: {type: string}
    JobId:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: "^[0-9a-f]{32}$"}
  headers:
    RequestId:
      description: The request's id (given by the client or made by the server); every response has it.
      schema: {type: string, minLength: 1, maxLength: 128}
    Location:
      description: /v1/jobs/{id}
      schema: {type: string}
    RetryAfter:
      description: Seconds to wait before trying again.
      schema: {type: integer}
  responses:
    Problem:
      description: A problem document.
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    BadScene:
      description: >-
        invalid-json or invalid-scene, with every error's JSON Pointer in `errors`; or
        invalid-parameter (a malformed header, e.g. Idempotency-Key).
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unauthorized:
      description: unauthorized (missing or wrong bearer token).
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
        WWW-Authenticate: {schema: {type: string}}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    NotFound:
      description: not-found.
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Conflict:
      description: image-not-ready (queued or running), no-image (failed or canceled) or job-finished.
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    TooLarge:
      description: payload-too-large (body over --max-body-bytes), image-too-large (pixels over --max-pixels) or, from POST /v1/render, scene-too-large (its build needs more than --max-scene-memory-mb).
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    UnsupportedMediaType:
      description: unsupported-media-type (the body must be application/json).
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    QueueFull:
      description: queue-full.
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
        Retry-After: {$ref: "#/components/headers/RetryAfter"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    ShuttingDown:
      description: >-
        shutting-down (the server is draining after SIGTERM) or storage-unavailable (with --data-dir,
        the job could not be recorded on disk: disk full, a file size limit, an I/O error).
      headers:
        X-Request-Id: {$ref: "#/components/headers/RequestId"}
        Retry-After: {$ref: "#/components/headers/RetryAfter"}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    Scene:
      description: |
        A scene document, version 1 (docs/scene-format.md, schema scene.schema.json), within the
        default limits of `specula serve`: at most 4096 x 4096 pixels (--max-pixels), 4096 samples
        per pixel (--max-spp) and a max_depth of 32 (--max-depth). A server started with other limits
        answers 413 image-too-large or 400 invalid-scene beyond its own.
      allOf:
        - $ref: "scene.schema.json"
        - type: object
          properties:
            image:
              type: object
              properties:
                width: {maximum: 4096}
                height: {maximum: 4096}
            render:
              type: object
              properties:
                spp: {maximum: 4096}
                max_depth: {maximum: 32}
    JobState:
      type: string
      enum: [queued, running, succeeded, failed, canceled]
    JobStatus:
      type: object
      required: [id, state, image, progress, created_at, links]
      properties:
        id: {type: string, pattern: "^[0-9a-f]{32}$", description: 128 random bits}
        state: {$ref: "#/components/schemas/JobState"}
        queue_position: {type: integer, minimum: 1, description: "only when queued; 1 = next to start"}
        queue_eta_s:
          type: [number, "null"]
          minimum: 0
          description: >-
            Only when queued: seconds until a worker is expected to start the job, from the running
            jobs' ETAs and, for the jobs ahead, their planned samples at the cost per sample of the
            jobs finished lately. null until the server has finished a job to measure with.
        image:
          type: object
          required: [width, height, format]
          properties:
            width: {type: integer}
            height: {type: integer}
            format: {type: string, enum: [png, exr]}
        progress:
          type: object
          description: >-
            Never decreases. fraction is the share of the way to the end: samples_done of the samples
            planned, or for a job with render.target_error of the samples it is forecast to take (from
            each pixel's estimated error and its 1/sqrt(n) decay, updated after each pass), or of the
            time limit when that ends the job first. It is below 1 until the render stops, and 1 once
            succeeded.
          required: [fraction, samples_done, samples_planned, tiles_done, tiles_total, rays, elapsed_s, eta_s, error_estimate]
          properties:
            fraction: {type: number, minimum: 0, maximum: 1}
            samples_done: {type: integer}
            samples_planned: {type: integer}
            tiles_done: {type: integer, description: tile passes done}
            tiles_total: {type: integer}
            rays: {type: integer}
            elapsed_s: {type: number}
            eta_s:
              type: [number, "null"]
              minimum: 0
              description: >-
                Seconds left, from the rate of the work done in the last half of the elapsed time;
                null while queued and until 2% of the work or half a second has been timed (for a
                target_error job, until its first forecast). 0 once succeeded.
            error_estimate:
              type: [number, "null"]
              minimum: 0
              description: >-
                The image's estimated relative RMSE so far (root mean squared luminance error over
                mean luminance), from the difference of two independent halves of each pixel's
                samples. Present for the random sampler and for every job with target_error; null
                for stratified and sobol without a target (their halves are not independent, an
                estimate would be wrong) and before two samples per pixel.
        result:
          type: object
          description: Present once succeeded.
          properties:
            render_status:
              type: string
              enum: [completed, time_limit]
              description: time_limit when the scene's own render.time_limit_s stopped it early
            render_seconds: {type: number}
            rays: {type: integer}
            samples: {type: integer}
            image_bytes: {type: integer}
            error_estimate:
              type: [number, "null"]
              minimum: 0
              description: The final image's estimated relative RMSE (as progress.error_estimate).
        error:
          type: object
          description: Present once failed or canceled.
          required: [reason, message]
          properties:
            reason:
              type: string
              enum: [interrupted, time_limit, render_error, memory_limit, canceled, client_disconnected, shutdown]
            message: {type: string}
        storage_error:
          type: string
          description: >-
            Present when the job finished but its result could not be saved to --data-dir (the
            message says why, e.g. "File too large"). The result is still served from memory, but
            a restart reports the job as failed (interrupted).
        created_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time}
        finished_at: {type: string, format: date-time}
        links:
          type: object
          properties:
            self: {type: string}
            image: {type: string}
            events: {type: string}
    Problem:
      type: object
      description: >-
        RFC 9457 problem details. invalid-json and invalid-scene always carry `errors` (every
        offending value with its JSON Pointer) and `pointer` (the first one's).
      required: [type, title, status]
      properties:
        type:
          type: string
          format: uri
          enum:
            - https://specula.dev/problems/invalid-json
            - https://specula.dev/problems/invalid-scene
            - https://specula.dev/problems/invalid-parameter
            - https://specula.dev/problems/bad-request
            - https://specula.dev/problems/unauthorized
            - https://specula.dev/problems/not-found
            - https://specula.dev/problems/method-not-allowed
            - https://specula.dev/problems/not-acceptable
            - https://specula.dev/problems/request-timeout
            - https://specula.dev/problems/image-not-ready
            - https://specula.dev/problems/no-image
            - https://specula.dev/problems/job-finished
            - https://specula.dev/problems/payload-too-large
            - https://specula.dev/problems/image-too-large
            - https://specula.dev/problems/scene-too-large
            - https://specula.dev/problems/uri-too-long
            - https://specula.dev/problems/unsupported-media-type
            - https://specula.dev/problems/range-not-satisfiable
            - https://specula.dev/problems/idempotency-key-reused
            - https://specula.dev/problems/queue-full
            - https://specula.dev/problems/headers-too-large
            - https://specula.dev/problems/render-failed
            - https://specula.dev/problems/internal
            - https://specula.dev/problems/shutting-down
            - https://specula.dev/problems/storage-unavailable
            - https://specula.dev/problems/service-unavailable
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        request_id: {type: string, description: "the request's X-Request-Id, as in the access log"}
        job_id: {type: string, description: for problems about one job}
        state: {type: string, description: "the job's state, for problems about one job"}
        reason: {type: string, description: "render-failed and scene-too-large: the job's error reason"}
        pointer: {type: string, description: JSON Pointer of the offending value}
        limit: {type: integer, description: the limit that was exceeded}
        allow: {type: string, description: "method-not-allowed: the path's methods, as in Allow"}
        max_fields: {type: integer, description: "headers-too-large: header fields a request may have"}
        max_line_bytes: {type: integer, description: "headers-too-large: bytes of one header line"}
        max_bytes: {type: integer, description: "headers-too-large: bytes of all header lines; uri-too-long: of the request line"}
        head_timeout_s: {type: integer, description: "request-timeout: seconds from a request's first byte to its head's end"}
        body_timeout_s: {type: integer, description: "request-timeout: seconds from the head's end to the body's"}
        errors:
          type: array
          items:
            type: object
            required: [pointer, message]
            properties:
              pointer: {type: string, description: "RFC 6901 JSON Pointer; empty for the whole document"}
              message: {type: string}
      if:
        required: [type]
        properties:
          type:
            enum: [https://specula.dev/problems/invalid-json, https://specula.dev/problems/invalid-scene]
      then:
        required: [errors, pointer]
