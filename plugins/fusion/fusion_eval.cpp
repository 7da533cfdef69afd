#include "fusion_eval.hpp"

#include <fmt/format.h>
#include <time.h>
#include <algorithm>

#include <filesystem>
#include <ostream>
#include <vector>

#include "fusion_engine.hpp"

namespace marionette::fusion {

namespace {

// CPU time of this thread, so that the throughput measures the filter, not the machine's load.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct named_result {
  std::string trial;
  fusion_eval_result result;
};

nlohmann::json to_json(const fusion_eval_result& r) {
  return {{"samples", r.samples},
          {"rmse_total_deg", r.rmse.total_deg()},
          {"rmse_heading_deg", r.rmse.heading_deg()},
          {"rmse_inclination_deg", r.rmse.inclination_deg()},
          {"samples_per_second", r.samples_per_second}};
}

}  // namespace

fusion_eval_result evaluate_recording(const broad_recording& recording, const fusion_settings& settings) {
  fusion_engine engine(settings);
  fusion_eval_result result;
  std::vector<quat> estimates(recording.rows.size());
  mar_imu_sample in{};
  mar_motion_sample out{};
  const double start = cpu_seconds();
  for (std::size_t i = 0; i < recording.rows.size(); ++i) {
    const broad_row& row = recording.rows[i];
    in.t = in.host_t = row.t;
    in.seq = i;
    for (int k = 0; k < 3; ++k) {
      in.gyro[k] = row.gyro[k];
      in.accel[k] = row.accel[k];
      in.mag[k] = row.has_mag ? row.mag[k] : std::nan("");
    }
    in.temperature = std::nan("");
    in.flags = row.has_mag ? MAR_IMU_HAS_MAG : 0u;
    engine.process(in, out);
    estimates[i] = {out.q[0], out.q[1], out.q[2], out.q[3]};
  }
  const double seconds = cpu_seconds() - start;
  result.samples = recording.rows.size();
  result.samples_per_second = seconds > 0.0 ? static_cast<double>(result.samples) / seconds : 0.0;
  for (std::size_t i = 0; i < recording.rows.size(); ++i) {
    const broad_row& row = recording.rows[i];
    if (row.movement && row.has_truth) result.rmse.add(broad_error(estimates[i], row.truth));
  }
  return result;
}

int run_fusion_eval(const fusion_eval_options& options, std::ostream& out, std::ostream& err) {
  if (options.csv.empty() == options.all_dir.empty()) {
    err << "fusion-eval: give exactly one of --csv FILE or --all DIR\n";
    return 2;
  }
  if (options.filter != "robust" && options.filter != "paper") {
    err << "fusion-eval: unknown filter '" << options.filter << "' (robust or paper)\n";
    return 2;
  }
  fusion_settings settings;
  try {
    nlohmann::json params = nlohmann::json::parse(options.params_json.empty() ? "{}" : options.params_json);
    if (!params.is_object()) throw params_error("params: must be a JSON object");
    params["mode"] = options.filter;
    settings = parse_fusion_params(params);
  } catch (const nlohmann::json::parse_error& e) {
    err << "fusion-eval: bad params JSON: " << e.what() << "\n";
    return 2;
  } catch (const params_error& e) {
    err << "fusion-eval: bad params: " << e.what() << "\n";
    return 2;
  }

  std::vector<std::string> files;
  if (!options.csv.empty()) {
    files.push_back(options.csv);
  } else {
    std::error_code ec;
    if (!std::filesystem::is_directory(options.all_dir, ec)) {
      err << "fusion-eval: " << options.all_dir << ": not a directory\n";
      return 2;
    }
    for (const auto& entry : std::filesystem::directory_iterator(options.all_dir, ec))
      if (entry.is_regular_file() && entry.path().extension() == ".csv")
        files.push_back(entry.path().string());
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      err << "fusion-eval: " << options.all_dir << ": no .csv files\n";
      return 2;
    }
  }

  std::vector<named_result> results;
  for (const std::string& file : files) {
    try {
      const broad_recording rec = read_broad_csv(file);
      results.push_back({std::filesystem::path(file).stem().string(), evaluate_recording(rec, settings)});
    } catch (const broad_csv_error& e) {
      err << "fusion-eval: " << e.what() << "\n";
      return 2;
    }
  }

  if (!options.csv.empty()) {
    const fusion_eval_result& r = results.front().result;
    if (options.json) {
      out << to_json(r).dump() << "\n";
    } else {
      out << fmt::format("{} ({} filter)\n", options.csv, options.filter)
          << fmt::format("samples:              {} ({} scored)\n", r.samples, r.rmse.count())
          << fmt::format("rmse total:           {:.3f} deg\n", r.rmse.total_deg())
          << fmt::format("rmse heading:         {:.3f} deg\n", r.rmse.heading_deg())
          << fmt::format("rmse inclination:     {:.3f} deg\n", r.rmse.inclination_deg())
          << fmt::format("samples per second:   {:.0f}\n", r.samples_per_second);
    }
    return 0;
  }

  double total = 0, heading = 0, inclination = 0, rate = 0;
  std::size_t samples = 0;
  for (const auto& [trial, r] : results) {
    total += r.rmse.total_deg();
    heading += r.rmse.heading_deg();
    inclination += r.rmse.inclination_deg();
    rate += r.samples_per_second;
    samples += r.samples;
  }
  const double n = static_cast<double>(results.size());
  if (options.json) {
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& [trial, r] : results) {
      nlohmann::json j = to_json(r);
      j["trial"] = trial;
      trials.push_back(j);
    }
    out << nlohmann::json{{"filter", options.filter},
                          {"trials", trials},
                          {"mean",
                           {{"samples", samples},
                            {"rmse_total_deg", total / n},
                            {"rmse_heading_deg", heading / n},
                            {"rmse_inclination_deg", inclination / n},
                            {"samples_per_second", rate / n}}}}
               .dump()
        << "\n";
    return 0;
  }
  out << fmt::format("{:<40} {:>8} {:>8} {:>12} {:>12}\n", "trial (" + options.filter + ")", "total",
                     "heading", "inclination", "samples/s");
  for (const auto& [trial, r] : results)
    out << fmt::format("{:<40} {:>8.3f} {:>8.3f} {:>12.3f} {:>12.0f}\n", trial, r.rmse.total_deg(),
                       r.rmse.heading_deg(), r.rmse.inclination_deg(), r.samples_per_second);
  out << fmt::format("{:<40} {:>8.3f} {:>8.3f} {:>12.3f} {:>12.0f}\n", "mean", total / n, heading / n,
                     inclination / n, rate / n);
  return 0;
}

}  // namespace marionette::fusion
