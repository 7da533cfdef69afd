// The parameter schema as a constant for the stage descriptor. It must equal fusion_params_schema(),
// built from the parameter table in fusion_params.cpp (a unit test compares them).
#include "complementary_stage.hpp"

namespace marionette::fusion {

const char complementary_params_schema[] = R"json(
{
 "additionalProperties": false,
 "properties": {
  "bias": {
   "additionalProperties": false,
   "default": {},
   "properties": {
    "at_rest": {
     "default": true,
     "description": "estimate the gyro bias at rest",
     "type": "boolean"
    },
    "clip_dps": {
     "default": 2.0,
     "description": "largest bias considered, deg/s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "forgetting_time_s": {
     "default": 100.0,
     "description": "time for the uncertainty to regrow by 0.1 deg/s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "in_motion": {
     "default": true,
     "description": "estimate the gyro bias in motion",
     "type": "boolean"
    },
    "persist": {
     "default": true,
     "description": "save the bias in the stage's data dir and restore it",
     "type": "boolean"
    },
    "sigma_init_dps": {
     "default": 0.5,
     "description": "prior uncertainty of the bias, deg/s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "sigma_motion_dps": {
     "default": 0.1,
     "description": "noise of the bias measurement in motion, deg/s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "sigma_rest_dps": {
     "default": 0.03,
     "description": "noise of the bias measurement at rest, deg/s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "vertical_forgetting": {
     "default": 0.0001,
     "description": "weight of the vertical axis in motion",
     "maximum": 1.0,
     "minimum": 0.0,
     "type": "number"
    }
   },
   "type": "object"
  },
  "calibration": {
   "additionalProperties": false,
   "default": {},
   "properties": {
    "accel_matrix": {
     "default": [
      [
       1.0,
       0.0,
       0.0
      ],
      [
       0.0,
       1.0,
       0.0
      ],
      [
       0.0,
       0.0,
       1.0
      ]
     ],
     "description": "accelerometer scale and misalignment, rows: a = M (raw - offset)",
     "items": {
      "items": {
       "type": "number"
      },
      "maxItems": 3,
      "minItems": 3,
      "type": "array"
     },
     "maxItems": 3,
     "minItems": 3,
     "type": "array"
    },
    "accel_offset": {
     "default": [
      0.0,
      0.0,
      0.0
     ],
     "description": "accelerometer offset, m/s^2",
     "items": {
      "type": "number"
     },
     "maxItems": 3,
     "minItems": 3,
     "type": "array"
    },
    "gyro_offset": {
     "default": [
      0.0,
      0.0,
      0.0
     ],
     "description": "gyro offset, rad/s",
     "items": {
      "type": "number"
     },
     "maxItems": 3,
     "minItems": 3,
     "type": "array"
    },
    "gyro_temperature_coeff": {
     "default": [
      0.0,
      0.0,
      0.0
     ],
     "description": "gyro offset change per degree C, rad/s/C",
     "items": {
      "type": "number"
     },
     "maxItems": 3,
     "minItems": 3,
     "type": "array"
    },
    "gyro_temperature_ref_c": {
     "default": 25.0,
     "description": "temperature of gyro_offset, C",
     "type": "number"
    },
    "mag_matrix": {
     "default": [
      [
       1.0,
       0.0,
       0.0
      ],
      [
       0.0,
       1.0,
       0.0
      ],
      [
       0.0,
       0.0,
       1.0
      ]
     ],
     "description": "soft iron matrix, rows: m = M (raw - offset)",
     "items": {
      "items": {
       "type": "number"
      },
      "maxItems": 3,
      "minItems": 3,
      "type": "array"
     },
     "maxItems": 3,
     "minItems": 3,
     "type": "array"
    },
    "mag_offset": {
     "default": [
      0.0,
      0.0,
      0.0
     ],
     "description": "hard iron offset, uT",
     "items": {
      "type": "number"
     },
     "maxItems": 3,
     "minItems": 3,
     "type": "array"
    }
   },
   "type": "object"
  },
  "gravity_ms2": {
   "default": 9.81,
   "description": "G of equation 12, m/s^2",
   "exclusiveMinimum": 0.0,
   "type": "number"
  },
  "ki": {
   "default": 0.0,
   "description": "paper mode: integral gain K_i (eq 10)",
   "minimum": 0.0,
   "type": "number"
  },
  "kp": {
   "default": 0.5,
   "description": "paper mode: proportional gain K_p (eq 10)",
   "minimum": 0.0,
   "type": "number"
  },
  "lowpass": {
   "additionalProperties": false,
   "default": {},
   "properties": {
    "accel_hz": {
     "default": 0.0,
     "description": "accelerometer low-pass cut-off, Hz (0 = off)",
     "minimum": 0.0,
     "type": "number"
    },
    "gyro_hz": {
     "default": 0.0,
     "description": "gyro low-pass cut-off, Hz (0 = off)",
     "minimum": 0.0,
     "type": "number"
    },
    "mag_hz": {
     "default": 0.0,
     "description": "magnetometer low-pass cut-off, Hz (0 = off)",
     "minimum": 0.0,
     "type": "number"
    }
   },
   "type": "object"
  },
  "mag_rejection": {
   "additionalProperties": false,
   "default": {},
   "properties": {
    "current_tau_s": {
     "default": 0.05,
     "description": "low-pass of the measured norm and dip, s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "dip_threshold_deg": {
     "default": 10.0,
     "description": "dip deviation that is a disturbance, deg",
     "exclusiveMinimum": 0.0,
     "maximum": 90.0,
     "type": "number"
    },
    "enabled": {
     "default": true,
     "description": "detect and reject magnetic disturbances",
     "type": "boolean"
    },
    "max_rejection_time_s": {
     "default": 60.0,
     "description": "longest full rejection, s",
     "minimum": 0.0,
     "type": "number"
    },
    "min_undisturbed_time_s": {
     "default": 0.5,
     "description": "agreement needed to end a disturbance, s",
     "minimum": 0.0,
     "type": "number"
    },
    "new_first_time_s": {
     "default": 5.0,
     "description": "the same for the first reference, s",
     "minimum": 0.0,
     "type": "number"
    },
    "new_min_gyro_dps": {
     "default": 20.0,
     "description": "rate that counts as motion for that, deg/s",
     "minimum": 0.0,
     "type": "number"
    },
    "new_time_s": {
     "default": 20.0,
     "description": "consistent field in motion to accept it, s",
     "minimum": 0.0,
     "type": "number"
    },
    "norm_threshold": {
     "default": 0.1,
     "description": "relative norm deviation that is a disturbance",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "ref_tau_s": {
     "default": 20.0,
     "description": "adaptation time of the reference, s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "rejection_factor": {
     "default": 2.0,
     "description": "gain divisor after the longest rejection",
     "minimum": 1.0,
     "type": "number"
    }
   },
   "type": "object"
  },
  "mode": {
   "default": "robust",
   "description": "robust (default): heading-only magnetometer, inertial-frame accelerometer low-pass, bias estimation, disturbance rejection; paper: equations 1 to 10 as published",
   "enum": [
    "robust",
    "paper"
   ],
   "type": "string"
  },
  "paper_init": {
   "default": "reference",
   "description": "paper mode, first orientation: reference (the published reference run's construction, which the mode reproduces) or aligned (the orientation that explains the first sample)",
   "enum": [
    "reference",
    "aligned"
   ],
   "type": "string"
  },
  "rest": {
   "additionalProperties": false,
   "default": {},
   "properties": {
    "accel_threshold_ms2": {
     "default": 0.5,
     "description": "accelerometer deviation allowed at rest, m/s^2",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "filter_tau_s": {
     "default": 0.5,
     "description": "low-pass time constant of the rest reference, s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "gyro_threshold_dps": {
     "default": 2.0,
     "description": "gyro deviation allowed at rest, deg/s",
     "exclusiveMinimum": 0.0,
     "type": "number"
    },
    "min_time_s": {
     "default": 1.5,
     "description": "stillness needed before rest is declared, s",
     "minimum": 0.0,
     "type": "number"
    }
   },
   "type": "object"
  },
  "tau_accel_s": {
   "default": 3.0,
   "description": "robust: time constant of the inclination correction (acceleration low-pass in the inertial frame), s",
   "exclusiveMinimum": 0.0,
   "type": "number"
  },
  "tau_mag_s": {
   "default": 9.0,
   "description": "robust: time constant of the heading correction, s",
   "minimum": 0.0,
   "type": "number"
  },
  "use_mag": {
   "default": true,
   "description": "use the magnetometer when samples carry one",
   "type": "boolean"
  }
 },
 "type": "object"
}
)json";

}  // namespace marionette::fusion
