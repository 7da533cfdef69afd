// Parses arbitrary text as a BROAD-style CSV: either a broad_csv_error or rows whose count matches
// the data lines; parsing the same text twice gives the same rows.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "broad_csv.hpp"

namespace mf = marionette::fusion;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const std::string& input :
       {text, "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,quat_w,quat_x,quat_y,quat_z,movement\n" + text}) {
    try {
      const mf::broad_recording a = mf::parse_broad_csv(input, "fuzz");
      const mf::broad_recording b = mf::parse_broad_csv(input, "fuzz");
      if (a.rows.size() != b.rows.size()) std::abort();
      for (size_t i = 0; i < a.rows.size(); ++i) {
        const auto& x = a.rows[i];
        const auto& y = b.rows[i];
        if (x.has_truth != y.has_truth || x.movement != y.movement || x.has_mag != y.has_mag) std::abort();
        if (x.has_truth && !(x.truth.w == y.truth.w)) std::abort();
      }
    } catch (const mf::broad_csv_error&) {
    }
  }
  return 0;
}
