// The JSON Schema of the recognizer.dtw params (the subset the daemon validates; every optional
// field has its default).
#pragma once

namespace marionette::recognizer {

inline constexpr char recognizer_params_schema[] = R"json({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "features": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "channels": {
          "type": "array", "minItems": 1,
          "default": [{"name": "linear_accel_local", "weight": 1.0}, {"name": "gyro", "weight": 1.0}, {"name": "tilt", "weight": 1.0}],
          "items": {"type": "object", "additionalProperties": false, "required": ["name"],
                    "properties": {"name": {"type": "string", "enum": ["linear_accel", "linear_accel_local", "linear_accel_body", "gyro", "euler", "rotation", "tilt", "accel", "mag", "extra"]},
                                   "weight": {"type": "number", "minimum": 0, "default": 1.0}}}
        },
        "normalise": {"type": "string", "enum": ["zscore", "group", "none"], "default": "group"},
        "zscore_floor": {"type": "number", "exclusiveMinimum": 0, "default": 0.05},
        "smoothing": {"type": "number", "minimum": 0, "maximum": 10, "default": 0, "description": "centred moving average over this many seconds (0: off)"}
      }
    },
    "segmentation": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "mode": {"type": "string", "enum": ["both", "auto", "button", "off"], "default": "both"},
        "accel_threshold_g": {"type": "number", "minimum": 0, "default": 0.2},
        "gyro_threshold_dps": {"type": "number", "minimum": 0, "default": 20},
        "merge_gap": {"type": "number", "minimum": 0, "default": 0.3},
        "min_pause": {"type": "number", "minimum": 0, "default": 0.1},
        "min_duration": {"type": "number", "minimum": 0, "default": 0.15},
        "max_duration": {"type": "number", "exclusiveMinimum": 0, "default": 10},
        "validate_with_gyro": {"type": "boolean", "default": true},
        "min_gyro_time": {"type": "number", "minimum": 0, "default": 0.04},
        "padding": {"type": "number", "minimum": 0, "maximum": 2, "default": 0.3},
        "padding_fraction": {"type": "number", "minimum": 0, "maximum": 1, "default": 0.15}
      }
    },
    "dtw": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "band": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.2},
        "max_length_ratio": {"type": "number", "minimum": 1, "default": 2}
      }
    },
    "training": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "templates": {"type": ["integer", "string"], "default": 1, "description": "templates per class: a count or \"all\""},
        "threshold_rule": {"type": "string", "enum": ["scaled", "mean", "margin", "paper"], "default": "mean"},
        "margin_k": {"type": "number", "minimum": 0, "default": 3},
        "scale": {"type": "number", "exclusiveMinimum": 0, "default": 1.3},
        "recent_examples": {"type": "integer", "minimum": 0, "maximum": 100, "default": 5, "description": "template adaptation: a class keeps this many of its latest recognitions as extra templates (0: off)"},
        "adoption_ratio": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.8, "description": "template adaptation takes a recognition only when its class's distance is at most this fraction of the next class's"}
      }
    },
    "recognition": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "candidates": {"type": "integer", "minimum": 1, "maximum": 16, "default": 3},
        "null_class": {"type": "boolean", "default": true},
        "max_ratio": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 1, "description": "nearest / second-nearest class distance above which a gesture is rejected (1: off)"}
      }
    },
    "early": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "enabled": {"type": "boolean", "default": true},
        "interval": {"type": "number", "minimum": 0, "default": 0.1},
        "min_progress": {"type": "number", "minimum": 0, "maximum": 1, "default": 0.2}
      }
    },
    "limits": {
      "type": "object", "additionalProperties": false, "default": {},
      "description": "what REST may add: each bounds the training work of one request",
      "properties": {
        "classes": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 64},
        "examples_per_class": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 32, "description": "the user's own examples (adapted ones: training.recent_examples)"},
        "samples_per_example": {"type": "integer", "minimum": 3, "maximum": 100000, "default": 2000, "description": "motion samples of a posted or recorded example (20 s at 100 Hz), or feature rows"},
        "examples_per_request": {"type": "integer", "minimum": 1, "maximum": 100000, "default": 256}
      }
    },
    "store_file": {"type": "string", "minLength": 1, "pattern": "^[A-Za-z0-9._-]+$", "default": "templates.json"},
    "initial_templates": {"type": "string", "format": "path", "default": "", "description": "template export that seeds a data dir with no store yet, relative to the config file (empty: start empty)"}
  }
})json";

}  // namespace marionette::recognizer
