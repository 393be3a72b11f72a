// --table: every row of the benchmark in a fresh process, then the markdown tables and the JSON of all
// rows.
#include "latency.hpp"

namespace snnpilot::latency {
namespace {

/// A number of a row's JSON (null, absent or not JSON: NaN).
double field(const std::string& json, const std::string& key) {
  const auto j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

/// Runs one row in a fresh process (a clean participant each time); its JSON, or "" on failure.
std::string run_row(const Options& base, const std::vector<std::string>& extra, const std::string& tag) {
  const std::string json = base.out + "." + tag + ".json";
  std::vector<std::string> args{"/proc/self/exe", "--json", json};
  if (base.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(base.domain)});
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = spawn_self(std::move(args));
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream f(json);
  std::string line;
  std::getline(f, line);
  if (line.empty()) std::fprintf(stderr, "latency: row %s failed (exit %d)\n", tag.c_str(), status);
  return line;
}

/// A table cell: the number, or "-" for NaN.
std::string cell(double v, int prec = 1) {
  return std::isnan(v) ? std::string("-") : num(v, prec);
}

/// `n` per 1000 of `of`, or "-" when `of` is not positive.
std::string per_1000(double n, double of) {
  return of > 0 ? cell(1000.0 * n / of, 2) : std::string("-");
}

/// What the sections of the table share: the options, the `-p model=` argument of the merged_snn rows, the
/// pacing arguments every paced row takes, the late and woke-late column names, and the rows' JSON and the
/// markdown so far.
struct Table {
  const Options& o;
  std::string model_param;
  std::vector<std::string> pacing;
  std::string late_name, wake_name;
  std::vector<std::string> rows_json{};
  std::ostringstream md{};
};

/// (transport, path, json) of a 500 Hz row, for the late-by-cause table.
using PacedRow = std::tuple<std::string, std::string, std::string>;
/// (transport, profile, path, json) of a blob row.
using BlobRow = std::tuple<std::string, std::string, std::string, std::string>;

/// The latency table: per transport and rate, a raw row and a merged_snn row. Returns the paced rows.
std::vector<PacedRow> latency_section(Table& tb, const std::vector<double>& rates,
                                      const std::string& load_before) {
  const Options& o = tb.o;
  auto& md = tb.md;
  const std::string wake_mode =
      o.spin_us > 0 ? "sleep_until the step - " + num(o.spin_us, 0) + " us, then spin" : "sleep_until";
  std::vector<PacedRow> paced_rows;
  if (!rates.empty()) {
    md << "## IMU -> torque latency (" << o.steps << " steps per row; load average before: " << load_before
       << "; pinger wake-up: " << wake_mode << ")\n\n"
       << "| transport | rate | path | p50 us | p99 us | p99.9 us | max us | lost | " << tb.late_name
       << " after due | pipeline/raw p50 | SNN step us (mean/max) |\n"
       << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  }
  for (const auto& t : o.transports) {
    for (double rate : rates) {
      std::vector<std::string> common{"--transport", t,         "--rate",
                                      num(rate, 0),  "--steps", std::to_string(o.steps)};
      common.insert(common.end(), tb.pacing.begin(), tb.pacing.end());
      std::vector<std::string> raw = common, comp = common;
      raw.insert(raw.end(), {"--mode", "raw"});
      comp.insert(comp.end(), {"--mode", "component", "--component", "merged_snn", "-p", tb.model_param});
      const std::string tag = t + "_" + rate_name(rate);
      const std::string jr = run_row(o, raw, tag + "_raw"), jc = run_row(o, comp, tag + "_snn");
      tb.rows_json.push_back(jr.empty() ? "null" : jr);
      tb.rows_json.push_back(jc.empty() ? "null" : jc);
      const double ratio = field(jc, "p50_us") / field(jr, "p50_us");
      for (const auto* j : {&jr, &jc}) {
        const bool is_raw = j == &jr;
        const std::string path = is_raw ? "raw Fast DDS" : "merged_snn";
        if (rate > 0) paced_rows.emplace_back(t, path, *j);
        md << "| " << t << " | " << rate_name(rate) << " | " << path << " | " << cell(field(*j, "p50_us"))
           << " | " << cell(field(*j, "p99_us")) << " | " << cell(field(*j, "p999_us")) << " | "
           << cell(field(*j, "max_us")) << " | " << cell(field(*j, "lost"), 0) << " | "
           << (rate > 0 ? cell(field(*j, "late"), 0) : "-") << " | " << (is_raw ? "" : cell(ratio, 2))
           << " | "
           << (is_raw ? "" : cell(field(*j, "step_us_mean"), 1) + " / " + cell(field(*j, "step_us_max"), 0))
           << " |\n";
      }
    }
  }
  return paced_rows;
}

/// The late 500 Hz steps of the paced rows by cause.
void late_cause_section(Table& tb, const std::vector<PacedRow>& paced_rows) {
  if (paced_rows.empty()) return;
  auto& md = tb.md;
  md << "\n## Late 500 Hz steps by cause (the rows above; each late step counted once, in this order: its "
        "round trip (imu write -> torque taken) > one period (2000 us); else the pinger "
     << tb.wake_name
     << " after the step was due; else the pinger was still busy with an earlier step when this one fell "
        "due (behind: a late torque or a late wake-up before it); else other. The last three columns "
        "count every measured step.)\n\n"
     << "| transport | path | " << tb.late_name << " after due | of which: round trip > 2000 us | pinger "
     << tb.wake_name << " | pinger behind | other | all steps: pinger " << tb.wake_name
     << " | max wake-up delay us | all steps: round trip > 2000 us |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [t, path, j] : paced_rows)
    md << "| " << t << " | " << path << " | " << cell(field(j, "late"), 0) << " | "
       << cell(field(j, "late_rtt"), 0) << " | " << cell(field(j, "late_wake"), 0) << " | "
       << cell(field(j, "late_behind"), 0) << " | " << cell(field(j, "late_other"), 0) << " | "
       << cell(field(j, "woke_late"), 0) << " | " << cell(field(j, "max_wake_us")) << " | "
       << cell(field(j, "rtt_over_period"), 0) << " |\n";
}

/// The 10 kHz open-loop loss rows (not intra): shipped QoS and 1000-deep history, raw and merged_snn.
void loss_section(Table& tb) {
  const Options& o = tb.o;
  const std::string src = SNNPILOT_SOURCE_DIR;
  auto& md = tb.md;
  md << "\n## Loss at 10 kHz (open loop, " << o.loss_steps
     << " steps, paced by sleep_until alone; lost = imu sent whose torque never came back; shipped QoS, "
        "and the same QoS with a "
        "1000-deep history, bench/latency/dds_deep_*.xml)\n\n"
     << "| transport | QoS | path | sent | lost | p50 us | p99 us | max us "
        "|\n|---|---|---|---:|---:|---:|---:|---:|\n";
  for (const auto& t : o.transports) {
    if (t == "intra") continue;
    for (const bool deep : {false, true}) {
      for (const bool raw : {true, false}) {
        std::vector<std::string> a{
            "--transport", t, "--rate", "10000", "--open-loop", "--steps", std::to_string(o.loss_steps)};
        // paced by sleep_until alone: spinning ahead of a 100 us period would be a busy loop
        a.insert(a.end(), {"--spin-us", "0"});
        if (deep) a.insert(a.end(), {"--profiles", src + "/bench/latency/dds_deep_" + t + ".xml"});
        if (raw)
          a.insert(a.end(), {"--mode", "raw"});
        else
          a.insert(a.end(), {"--mode", "component", "--component", "merged_snn", "-p", tb.model_param});
        const std::string j = run_row(o, a, t + "_10k_" + (deep ? "deep_" : "") + (raw ? "raw" : "snn"));
        tb.rows_json.push_back(j.empty() ? "null" : j);
        md << "| " << t << " | " << (deep ? "depth 1000" : "shipped") << " | "
           << (raw ? "raw Fast DDS" : "merged_snn") << " | " << cell(field(j, "sent"), 0) << " | "
           << cell(field(j, "lost"), 0) << " | " << cell(field(j, "p50_us")) << " | "
           << cell(field(j, "p99_us")) << " | " << cell(field(j, "max_us")) << " |\n";
      }
    }
  }
}

/// Runs the blob rows: 500 Hz with a blob every --blob-every-ms, over shm and over udp with two profiles,
/// raw and merged_snn.
std::vector<BlobRow> run_blob_rows(Table& tb) {
  const Options& o = tb.o;
  const std::string src = SNNPILOT_SOURCE_DIR;
  const std::vector<std::pair<std::string, std::string>> links{
      {"shm", ""}, {"udp", src + "/config/dds_udp.xml"}, {"udp", src + "/config/dds_flow.xml"}};
  std::vector<BlobRow> blob_rows;
  for (const auto& [t, prof] : links) {
    for (const bool raw : {true, false}) {
      std::vector<std::string> a{"--transport",      t,
                                 "--rate",           "500",
                                 "--steps",          std::to_string(o.blob_steps),
                                 "--blob",           o.blob,
                                 "--blob-every-ms",  num(o.blob_every_ms, 0),
                                 "--blob-window-ms", num(o.blob_window_ms, 0)};
      a.insert(a.end(), tb.pacing.begin(), tb.pacing.end());
      if (!prof.empty()) a.insert(a.end(), {"--profiles", prof});
      if (raw)
        a.insert(a.end(), {"--mode", "raw"});
      else
        a.insert(a.end(), {"--mode", "component", "--component", "merged_snn", "-p", tb.model_param});
      const std::string pname = prof.empty() ? "dds_default.xml" : prof.substr(prof.rfind('/') + 1);
      const std::string j = run_row(o, a, t + "_blob_" + pname + "_" + (raw ? "raw" : "snn"));
      tb.rows_json.push_back(j.empty() ? "null" : j);
      blob_rows.emplace_back(t, pname, raw ? "raw Fast DDS" : "merged_snn", j);
    }
  }
  return blob_rows;
}

/// The blob tables: delivery per row, then the steps inside the blob windows and outside.
void blob_tables(Table& tb, const std::vector<BlobRow>& blob_rows) {
  const Options& o = tb.o;
  const std::string& late_name = tb.late_name;
  auto& md = tb.md;
  md << "\n## Weight blob during a 500 Hz stream (" << o.blob_steps << " steps, a blob every "
     << num(o.blob_every_ms, 0)
     << " ms; raw: write -> far listener's ack; merged_snn: write -> first torque of the new version, "
        "validation included)\n\n"
     << "| transport | profile | path | blob bytes | delivered | p50 ms | max ms | lost | " << late_name
     << " after due (rtt / woke / behind / other) | max us after due |\n"
     << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [t, pname, path, j] : blob_rows)
    md << "| " << t << " | " << pname << " | " << path << " | " << cell(field(j, "blob_bytes"), 0) << " | "
       << cell(field(j, "blobs_delivered"), 0) << "/" << cell(field(j, "blobs_sent"), 0) << " | "
       << cell(field(j, "blob_p50_ms"), 2) << " | " << cell(field(j, "blob_max_ms"), 2) << " | "
       << cell(field(j, "lost"), 0) << " | " << cell(field(j, "late"), 0) << " ("
       << cell(field(j, "late_rtt"), 0) << " / " << cell(field(j, "late_wake"), 0) << " / "
       << cell(field(j, "late_behind"), 0) << " / " << cell(field(j, "late_other"), 0) << ") | "
       << cell(field(j, "max_from_due_us")) << " |\n";
  md << "\n## 500 Hz steps inside blob windows and outside (the blob rows above; a window runs from one "
        "period before a blob's write to its delivery + "
     << num(o.blob_window_ms, 0)
     << " ms; a step is inside when it fell due inside one; rates per 1000 steps)\n\n"
     << "| transport | profile | path | steps inside | " << late_name
     << " inside | per 1000 | steps outside | " << late_name
     << " outside | per 1000 | round trip > 2000 us inside | per 1000 | round trip > 2000 us outside | per "
        "1000 |\n"
     << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [t, pname, path, j] : blob_rows) {
    const double in = field(j, "in_window_steps"), out = field(j, "out_window_steps");
    md << "| " << t << " | " << pname << " | " << path << " | " << cell(in, 0) << " | "
       << cell(field(j, "in_window_late"), 0) << " | " << per_1000(field(j, "in_window_late"), in) << " | "
       << cell(out, 0) << " | " << cell(field(j, "out_window_late"), 0) << " | "
       << per_1000(field(j, "out_window_late"), out) << " | " << cell(field(j, "in_window_rtt_over"), 0)
       << " | " << per_1000(field(j, "in_window_rtt_over"), in) << " | "
       << cell(field(j, "out_window_rtt_over"), 0) << " | " << per_1000(field(j, "out_window_rtt_over"), out)
       << " |\n";
  }
}

/// Ends the markdown with the load average after, writes PREFIX.md and PREFIX.json, prints the markdown.
void write_table(Table& tb, const std::string& load_before) {
  const Options& o = tb.o;
  const std::string load_after = loadavg();
  tb.md << "\nload average after: " << load_after << "; " << std::thread::hardware_concurrency() << " CPUs\n";
  std::ofstream(o.out + ".md") << tb.md.str();
  std::ofstream js(o.out + ".json");
  js << "{\"load_before\":\"" << load_before << "\",\"load_after\":\"" << load_after
     << "\",\"spin_us\":" << num(o.spin_us, 0) << ",\"rows\":[\n";
  for (std::size_t i = 0; i < tb.rows_json.size(); ++i)
    js << tb.rows_json[i] << (i + 1 < tb.rows_json.size() ? ",\n" : "\n");
  js << "]}\n";
  std::cout << "\n" << tb.md.str() << "\nwrote " << o.out << ".md and " << o.out << ".json\n";
}

}  // namespace

int run_table(const Options& o) {
  if (o.model.empty())
    throw Error("--table needs --model F.snnw (make one: snnpilot weights init --kind merged)");
  auto has = [&](const char* section) {
    return std::find(o.sections.begin(), o.sections.end(), section) != o.sections.end();
  };
  // (each row writes its JSON beside the table: the folder must exist before the first row)
  if (const auto dir = std::filesystem::path(o.out).parent_path(); !dir.empty())
    std::filesystem::create_directories(dir);
  const std::string load_before = loadavg();
  // Every row is paced the same way and judged by the same thresholds.
  Table tb{.o = o,
           .model_param = "model=" + o.model,
           .pacing = {"--spin-us", num(o.spin_us, 0), "--wake-late-us", num(o.wake_late_us, 0), "--late-us",
                      num(o.late_us, 0)},
           .late_name = "late > " + num(o.late_us, 0) + " us",
           .wake_name = "woke > " + num(o.wake_late_us, 0) + " us late"};
  std::vector<double> rates;
  if (has("500")) rates.push_back(500.0);
  if (has("flat")) rates.push_back(0.0);
  const std::vector<PacedRow> paced_rows = latency_section(tb, rates, load_before);
  late_cause_section(tb, paced_rows);
  if (has("loss")) loss_section(tb);
  if (has("blob") && !o.blob.empty()) {
    const std::vector<BlobRow> blob_rows = run_blob_rows(tb);
    blob_tables(tb, blob_rows);
  }
  write_table(tb, load_before);
  return 0;
}

}  // namespace snnpilot::latency
