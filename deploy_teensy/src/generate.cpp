// The generator: text of every file of the Teensy project, from the templates in deploy_teensy/templates/
// and the network. The C it writes is plain C99 that is also valid C++ (the host test compiles it with g++,
// the firmware with arm-none-eabi-gcc / Teensyduino as C).
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <fmt/printf.h>

#include "firmware_templates.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/deploy/teensy.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/snn/lif.hpp"

namespace snnpilot::deploy {
namespace {

using snn::Matrix;
using snn::NetworkParams;

// Shortest decimal that reads back as the same float (9 significant digits always do), as a C float
// literal.
std::string flit(float v) {
  std::string s = fmt::sprintf("%.9g", static_cast<double>(v));
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

void emit_floats(std::ostringstream& o, const std::string& name, const float* v, std::size_t n,
                 const std::string& comment) {
  o << "/* " << comment << " */\n";
  o << "static const float " << name << "[" << std::max<std::size_t>(n, 1) << "] SNN_NET_CONST_ATTR = {";
  if (n == 0) o << "0.0f";
  for (std::size_t k = 0; k < n; ++k) {
    if (k % 8 == 0) o << "\n   ";
    o << " " << flit(v[k]) << (k + 1 < n ? "," : "");
  }
  o << "};\n";
}

void emit_u16(std::ostringstream& o, const std::string& name, const std::vector<int>& v) {
  o << "static const uint16_t " << name << "[" << std::max<std::size_t>(v.size(), 1) << "] = {";
  if (v.empty()) o << "0";
  for (std::size_t k = 0; k < v.size(); ++k) o << (k ? ", " : "") << v[k];
  o << "};\n";
}

std::vector<int> nonzero_columns(const Matrix& w) {
  std::vector<int> c;
  for (Eigen::Index j = 0; j < w.cols(); ++j)
    if ((w.col(j).array() != 0.0f).any()) c.push_back(static_cast<int>(j));
  return c;
}

// The deck frame field holding a network input column.
std::string frame_field(const std::string& column) {
  static const std::pair<const char*, const char*> map[] = {{"gyro.x", "gyro_x_dps"},
                                                            {"gyro.y", "gyro_y_dps"},
                                                            {"gyro.z", "gyro_z_dps"},
                                                            {"acc.x", "acc_x_g"},
                                                            {"acc.y", "acc_y_g"},
                                                            {"acc.z", "acc_z_g"},
                                                            {"controller.roll", "roll_deg"},
                                                            {"controller.pitch", "pitch_deg"},
                                                            {"controller.yawRate", "yaw_rate_dps"}};
  for (auto& [c, f] : map)
    if (column == c) return f;
  return {};
}

// The options go into C identifiers, file names and the README as written: only names that cannot break
// out of them are accepted.
void check_options(const GenerateOptions& o) {
  static const std::regex sketch("[A-Za-z][A-Za-z0-9_]{0,62}");
  if (!std::regex_match(o.sketch, sketch))
    throw Error("--sketch `" + o.sketch.substr(0, 80) +
                "` is not a sketch name: a letter, then up to 62 letters, digits or underscores (it names "
                "a folder inside --out and its .ino)");
  static const std::regex serial("Serial[1-7]");
  if (!std::regex_match(o.serial, serial))
    throw Error("--serial `" + o.serial.substr(0, 80) +
                "` is not a Teensy 4.0 hardware UART: Serial1 to Serial7 (the deck connector is Serial1)");
}

void check_deployable(const NetworkParams& p) {
  p.check();
  if (p.kind != snn::NetworkKind::merged) {
    throw Error("a " + std::string(snn::to_string(p.kind)) +
                " network cannot run on the deck: the UART frame "
                "carries IMU and setpoints only (docs/method.md §5); deploy a merged network (`snnpilot "
                "merge EST CTRL "
                "--out merged.snnw`, or `snnpilot weights init --kind merged`)");
  }
  for (const auto& c : p.spec().inputs) {
    if (frame_field(c.name).empty())
      throw Error("network input `" + c.name + "` is not in the deck's UART frame");
  }
  if (p.n_outputs() != 3) {
    throw Error("the deck replies with 3 torques but the network has " + std::to_string(p.n_outputs()) +
                " outputs");
  }
  for (const auto& l : p.layers) {
    if (l.size() > 65535) throw Error("layer `" + l.name + "` has more than 65535 neurons");
  }
}

// Text from the blob (a model name is any printable ASCII) as the inside of a C comment: no "*/" to end it
// early, no "/*" for -Wcomment.
std::string comment_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (!out.empty() && ((out.back() == '*' && c == '/') || (out.back() == '/' && c == '*'))) out += ' ';
    out += c;
  }
  return out;
}

// Printable ASCII as the inside of a C string literal (quotes, backslashes and `?`, which could start a
// trigraph, escaped).
std::string c_string_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\' || c == '?') out += '\\';
    out += c;
  }
  return out;
}

std::string generated_banner(const NetworkParams& p) {
  std::ostringstream o;
  o << "/* Generated by `snnpilot deploy teensy` from model \"" << comment_text(p.name) << "\" version "
    << p.version << " (sizes";
  for (auto& l : p.layers) o << " " << l.size();
  o << "). Do not edit: regenerate. */\n";
  return o.str();
}

// ---------------------------------------------------------------------------------------------- templates

// The text of templates/NAME (or of the protocol header, "deck_uart.h"), embedded at configure time.
std::string_view template_text(std::string_view name) {
  for (const auto& [n, text] : kFirmwareTemplates)
    if (n == name) return text;
  throw std::logic_error("deploy_teensy: no template `" + std::string(name) + "`");
}

// templates/NAME with every @KEY@ replaced by values[KEY]. A placeholder without a value, or a value
// without a placeholder, is a bug of this file (every generation fills every template, so the tests find
// it).
std::string fill(std::string_view name, const std::map<std::string, std::string>& values) {
  const std::string_view t = template_text(name);
  std::string out;
  out.reserve(t.size());
  std::set<std::string> used;
  std::size_t k = 0;
  while (k < t.size()) {
    const std::size_t at = t.find('@', k);
    if (at == std::string_view::npos) break;
    const std::size_t close = t.find('@', at + 1);
    const std::string_view key =
        close == std::string_view::npos ? std::string_view{} : t.substr(at + 1, close - at - 1);
    const bool is_key = !key.empty() && key.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") ==
                                            std::string_view::npos;
    if (!is_key) {  // a lone '@' is text
      out.append(t.substr(k, at + 1 - k));
      k = at + 1;
      continue;
    }
    const auto v = values.find(std::string(key));
    if (v == values.end())
      throw std::logic_error("deploy_teensy: template `" + std::string(name) + "` has @" + std::string(key) +
                             "@ but no value was given for it");
    out.append(t.substr(k, at - k));
    out += v->second;
    used.insert(v->first);
    k = close + 1;
  }
  out.append(t.substr(std::min(k, t.size())));
  for (const auto& [key, value] : values)
    if (!used.count(key))
      throw std::logic_error("deploy_teensy: template `" + std::string(name) + "` has no @" + key + "@");
  return out;
}

// Layer l's members of SnnNetState ("l0_"), and the same reached through `st`.
std::string state_member(std::size_t l) {
  return "l" + std::to_string(l) + "_";
}
std::string layer_prefix(std::size_t l) {
  return "st->" + state_member(l);
}
std::string layer_size_macro(std::size_t l) {
  return "SNN_NET_L" + std::to_string(l) + "_N";
}

// "0 + st->l0_n_active + st->l1_n_active + ...": neurons that spiked in this step.
std::string spike_sum(const NetworkParams& p) {
  std::string s = "0";
  for (std::size_t l = 0; l < p.layers.size(); ++l) s += " + " + layer_prefix(l) + "n_active";
  return s;
}

// The helpers both steps (event and dense) share, with snn_runtime's state bound.
std::string helpers() {
  return fill("snn_helpers.c.in", {{"STATE_LIMIT", flit(snn::kStateLimit)}});
}

// ------------------------------------------------------------------------------------------------ snn_net.h

std::string net_h(const NetworkParams& p) {
  std::ostringstream sizes, state;
  int maxn = 1, total = 0;
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const std::string n = layer_size_macro(l);
    const std::string b = state_member(l);
    sizes << "#define " << n << " " << p.layers[l].size() << " /* " << p.layers[l].name << " */\n";
    state << "  float " << b << "i[" << n << "], " << b << "v[" << n << "], " << b << "s[" << n << "];\n"
          << "  uint16_t " << b << "active[" << n
          << "]; /* indices of the neurons that spiked, increasing */\n"
          << "  uint16_t " << b << "n_active;\n";
    maxn = std::max(maxn, p.layers[l].size());
    total += p.layers[l].size();
  }
  std::string inputs, outputs;
  for (auto& c : p.spec().inputs) inputs += " " + c.name + " [" + c.unit + "]";
  for (auto& c : p.spec().outputs) outputs += (outputs.empty() ? "" : " ") + c.name;
  return fill("snn_net.h.in", {{"BANNER", generated_banner(p)},
                               {"MODEL_NAME", c_string_text(p.name)},
                               {"MODEL_VERSION", std::to_string(p.version)},
                               {"N_INPUTS", std::to_string(p.n_inputs())},
                               {"N_OUTPUTS", std::to_string(p.n_outputs())},
                               {"N_LAYERS", std::to_string(p.layers.size())},
                               {"LAYER_SIZES", sizes.str()},
                               {"MAX_N", std::to_string(maxn)},
                               {"NEURONS", std::to_string(total)},
                               {"PRIME_STEPS", std::to_string(snn::kTakeoffPrimeSteps)},
                               {"INPUT_LIST", comment_text(inputs)},
                               {"OUTPUT_LIST", comment_text(outputs)},
                               {"LAYER_STATE", state.str()}});
}

// Per-layer neuron constants.
void emit_coefficients(std::ostringstream& o, const NetworkParams& p, const std::string& prefix) {
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& L = p.layers[l];
    const int n = L.size();
    if (L.integrator_count() == n) continue;  // only LIF updates read them (a layer of filter pairs alone)
    std::vector<float> c[3];
    for (int k = 0; k < n; ++k) {
      const snn::NeuronCoefficients nc = snn::neuron_coefficients(L, k);
      const float v[3] = {nc.alpha_i, nc.alpha_v, nc.theta};  // integrators: 1, 1, 1 (unused)
      for (int m = 0; m < 3; ++m) c[m].push_back(v[m]);
    }
    const char* names[3] = {"alpha_i", "alpha_v", "theta"};
    for (int m = 0; m < 3; ++m) {
      emit_floats(o, prefix + "l" + std::to_string(l) + "_" + names[m], c[m].data(), c[m].size(),
                  L.name + " " + names[m] + " (from the raw blob values, lif.hpp neuron_coefficients)");
    }
  }
}

// A layer's neurons as contiguous runs [begin, end) of one kind, in index order.
struct NeuronRun {
  int begin, end;
  bool integrator;
};
std::vector<NeuronRun> neuron_runs(const snn::LifLayerParams& L) {
  std::vector<NeuronRun> runs;
  for (int k = 0; k < L.size();) {
    const bool integ = L.is_integrator(k);
    int e = k;
    while (e < L.size() && L.is_integrator(e) == integ) ++e;
    runs.push_back({k, e, integ});
    k = e;
  }
  return runs;
}

// The neuron updates of layer l: its runs of LIF and integrator neurons, in index order (so the active
// list stays increasing).
std::string update_calls(const snn::LifLayerParams& L, const std::string& prefix, std::size_t l) {
  const std::string b = prefix + "l" + std::to_string(l) + "_";
  const std::string s = layer_prefix(l);
  std::ostringstream o;
  o << "  na = 0;\n";
  for (const NeuronRun& r : neuron_runs(L)) {
    const std::string args = std::to_string(r.begin) + ", " + std::to_string(r.end) + ", st->acc, " + s +
                             "i, " + s + "v, " + s + "s, " + s + "active, na";
    if (r.integrator)
      o << "  na = snn_update_integrator(" << args << ");\n";
    else
      o << "  na = snn_update_lif(" << args << ", " << b << "alpha_i, " << b << "alpha_v, " << b
        << "theta);\n";
  }
  o << "  " << s << "n_active = na;\n";
  return o.str();
}

// snn_net_prime's second half: the integrator neurons zeroed and the active lists rebuilt.
std::string prime_integrators(const NetworkParams& p) {
  std::ostringstream o;
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& L = p.layers[l];
    if (L.integrator_count() == 0) continue;
    const std::string s = layer_prefix(l);
    for (const NeuronRun& r : neuron_runs(L))
      if (r.integrator)
        o << "  for (k = " << r.begin << "; k < " << r.end << "; ++k) " << s << "i[k] = " << s
          << "v[k] = " << s << "s[k] = 0.0f;\n";
    o << "  na = 0;\n  for (k = 0; k < " << layer_size_macro(l) << "; ++k)\n    if (" << s << "s[k] != 0.0f) "
      << s << "active[na++] = (uint16_t)k;\n  " << s << "n_active = (uint16_t)na;\n";
  }
  return o.str();
}

// One `case l: return ...;` per layer.
std::string layer_cases(const NetworkParams& p, const std::function<std::string(std::size_t)>& value) {
  std::ostringstream o;
  for (std::size_t l = 0; l < p.layers.size(); ++l)
    o << "    case " << l << ":\n      return " << value(l) << ";\n";
  return o.str();
}

void emit_scales_and_readout_flags(std::ostringstream& o, const NetworkParams& p, const std::string& prefix) {
  emit_floats(o, "snn_in_scale", p.input_scale.data(), p.input_scale.size(), "network value = input x scale");
  emit_floats(o, "snn_out_scale", p.output_scale.data(), p.output_scale.size(), "output = readout / scale");
  const auto& last = p.layers.back();
  o << "/* integrator neurons of the last layer (their readout share is reported as the integral term) */\n";
  o << "static const uint8_t " << prefix << "last_integrator[" << last.size() << "] = {";
  for (int k = 0; k < last.size(); ++k) o << (k ? "," : "") << (last.is_integrator(k) ? 1 : 0);
  o << "};\n";
}

// ------------------------------------------------------------------------------------------------ snn_net.c

// The event step's weights (per presynaptic neuron), the lists of non-zero input columns and the neuron
// constants.
std::string net_constants(const NetworkParams& p) {
  std::ostringstream o;
  emit_scales_and_readout_flags(o, p, "snn_");
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& L = p.layers[l];
    const std::string b = "snn_l" + std::to_string(l) + "_";
    const auto shape = [](const Matrix& w) {
      return std::to_string(w.cols()) + " columns of " + std::to_string(w.rows());
    };
    emit_floats(o, b + "ff", L.w_ff.data(), static_cast<std::size_t>(L.w_ff.size()),
                L.name + ".w_ff, " + shape(L.w_ff));
    if (l == 0) emit_u16(o, b + "ff_cols", nonzero_columns(L.w_ff));
    if (L.has_direct_input()) {
      emit_floats(o, b + "in", L.w_in.data(), static_cast<std::size_t>(L.w_in.size()),
                  L.name + ".w_in, " + shape(L.w_in));
      emit_u16(o, b + "in_cols", nonzero_columns(L.w_in));
    }
    if (L.recurrent())
      emit_floats(o, b + "rec", L.w_rec.data(), static_cast<std::size_t>(L.w_rec.size()),
                  L.name + ".w_rec, " + shape(L.w_rec));
  }
  emit_floats(o, "snn_readout", p.readout.w.data(), static_cast<std::size_t>(p.readout.w.size()),
              "readout.w, " + std::to_string(p.readout.w.cols()) + " columns of " +
                  std::to_string(p.readout.w.rows()));
  emit_coefficients(o, p, "snn_");
  return o.str();
}

// The event step's layers: only the columns of the neurons that spiked are added.
std::string net_layers(const NetworkParams& p) {
  std::ostringstream o;
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& L = p.layers[l];
    const std::string n = layer_size_macro(l), b = "snn_l" + std::to_string(l) + "_", s = layer_prefix(l);
    o << "  /* " << L.name << " */\n";
    o << "  snn_zero(st->acc, " << n << ");\n";
    if (l == 0) {
      const int c = static_cast<int>(nonzero_columns(L.w_ff).size());
      o << "  snn_add_scaled_columns(st->acc, " << b << "ff, " << n << ", st->u, " << b << "ff_cols, " << c
        << ");\n";
      o << "  ops += " << n << " * " << c << "u;\n";
    } else {
      const std::string prev = layer_prefix(l - 1);
      o << "  snn_add_columns(st->acc, " << b << "ff, " << n << ", " << prev << "active, " << prev
        << "n_active);\n";
      o << "  ops += " << n << " * (uint32_t)" << prev << "n_active;\n";
    }
    if (L.has_direct_input()) {
      const int c = static_cast<int>(nonzero_columns(L.w_in).size());
      o << "  snn_add_scaled_columns(st->acc, " << b << "in, " << n << ", st->u, " << b << "in_cols, " << c
        << ");\n";
      o << "  ops += " << n << " * " << c << "u;\n";
    }
    if (L.recurrent()) {
      o << "  snn_add_columns(st->acc, " << b << "rec, " << n << ", " << s << "active, " << s
        << "n_active);\n";
      o << "  ops += " << n << " * (uint32_t)" << s << "n_active;\n";
    }
    o << update_calls(L, "snn_", l);
  }
  return o.str();
}

std::string net_c(const NetworkParams& p) {
  return fill("snn_net.c.in",
              {{"BANNER", generated_banner(p)},
               {"HELPERS", helpers()},
               {"EVENT_COLUMNS", fill("snn_event_columns.c.in", {})},
               {"CONSTANTS", net_constants(p)},
               {"SPIKE_CASES", layer_cases(p, [](std::size_t l) { return layer_prefix(l) + "s"; })},
               {"SIZE_CASES", layer_cases(p, layer_size_macro)},
               {"PRIME_INTEGRATORS", prime_integrators(p)},
               {"STEP_INPUT", fill("step_input.c.in", {})},
               {"LAYERS", net_layers(p)},
               {"LAST", layer_prefix(p.layers.size() - 1)},
               {"STEP_OUTPUT", fill("step_output.c.in", {{"SPIKES", spike_sum(p)}})}});
}

// ----------------------------------------------------------------------------------------------- dense step

void emit_row_major(std::ostringstream& o, const std::string& name, const Matrix& w,
                    const std::string& comment) {
  std::vector<float> r(static_cast<std::size_t>(w.size()));
  for (Eigen::Index i = 0; i < w.rows(); ++i)
    for (Eigen::Index j = 0; j < w.cols(); ++j) r[static_cast<std::size_t>(i * w.cols() + j)] = w(i, j);
  emit_floats(o, name, r.data(), r.size(), comment);
}

std::string dense_constants(const NetworkParams& p) {
  std::ostringstream o;
  emit_scales_and_readout_flags(o, p, "snn_dense_");
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& L = p.layers[l];
    const std::string b = "snn_dense_l" + std::to_string(l) + "_";
    emit_row_major(o, b + "ff", L.w_ff, L.name + ".w_ff, row-major");
    if (L.has_direct_input()) emit_row_major(o, b + "in", L.w_in, L.name + ".w_in, row-major");
    if (L.recurrent()) emit_row_major(o, b + "rec", L.w_rec, L.name + ".w_rec, row-major");
  }
  emit_row_major(o, "snn_dense_readout", p.readout.w, "readout.w, row-major");
  emit_coefficients(o, p, "snn_dense_");
  return o.str();
}

// The dense step's layers: every weight every step.
std::string dense_layers(const NetworkParams& p) {
  std::ostringstream o;
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const auto& L = p.layers[l];
    const std::string n = layer_size_macro(l), b = "snn_dense_l" + std::to_string(l) + "_",
                      s = layer_prefix(l);
    const std::string x = l == 0 ? "st->u" : layer_prefix(l - 1) + "s";
    o << "  /* " << L.name << ": W_ff x, then W_in u, then W_rec s_prev, per neuron in that order */\n";
    o << "  snn_zero(st->acc, " << n << ");\n";
    o << "  snn_dense_matvec(st->acc, " << b << "ff, " << n << ", " << L.w_ff.cols() << ", " << x << ");\n";
    std::int64_t ops = L.w_ff.size();
    if (L.has_direct_input()) {
      o << "  snn_dense_matvec(st->acc, " << b << "in, " << n << ", " << L.w_in.cols() << ", st->u);\n";
      ops += L.w_in.size();
    }
    if (L.recurrent()) {
      o << "  snn_dense_matvec(st->acc, " << b << "rec, " << n << ", " << n << ", " << s << "s);\n";
      ops += L.w_rec.size();
    }
    o << "  ops += " << ops << "u;\n";
    o << update_calls(L, "snn_dense_", l);
  }
  return o.str();
}

std::string dense_c(const NetworkParams& p) {
  const std::size_t last = p.layers.size() - 1;
  return fill("snn_dense.c.in", {{"BANNER", generated_banner(p)},
                                 {"HELPERS", helpers()},
                                 {"CONSTANTS", dense_constants(p)},
                                 {"STEP_INPUT", fill("step_input.c.in", {})},
                                 {"LAYERS", dense_layers(p)},
                                 {"LAST_LAYER", std::to_string(last)},
                                 {"LAST", layer_prefix(last)},
                                 {"READOUT_OPS", std::to_string(p.readout.w.size())},
                                 {"STEP_OUTPUT", fill("step_output.c.in", {{"SPIKES", spike_sum(p)}})}});
}

// --------------------------------------------------------------------------------------------- deck logic

std::string deck_c(const NetworkParams& p) {
  std::ostringstream in;
  int k = 0;
  for (const auto& c : p.spec().inputs)
    in << "  in[" << k++ << "] = f->" << frame_field(c.name) << "; /* " << c.name << " */\n";
  return fill("snn_deck.c.in", {{"BANNER", generated_banner(p)}, {"FRAME_INPUTS", in.str()}});
}

// --------------------------------------------------------------------------------------- qemu benchmark

std::string bench_inputs_h(const NetworkParams& p, const GenerateOptions& opt) {
  Matrix in = opt.bench_inputs;
  if (in.size() == 0) {
    snn::Rng rng(opt.bench_seed);
    in = snn::synthetic_inputs(p.kind, opt.bench_steps, rng);
  }
  if (in.rows() != p.n_inputs())
    throw Error("benchmark inputs have " + std::to_string(in.rows()) + " rows but the network takes " +
                std::to_string(p.n_inputs()) + " inputs");
  std::ostringstream o;
  o << generated_banner(p);
  o << "/* Benchmark inputs, one row per 2 ms step, network input order, Crazyflie units. */\n";
  o << "#ifndef SNN_BENCH_INPUTS_H\n#define SNN_BENCH_INPUTS_H\n\n#include <stdint.h>\n\n";
  o << "#define SNN_BENCH_STEPS " << in.cols() << "\n";
  o << "static const float snn_bench_inputs[SNN_BENCH_STEPS][" << in.rows() << "] = {\n";
  for (Eigen::Index t = 0; t < in.cols(); ++t) {
    o << "    {";
    for (Eigen::Index k = 0; k < in.rows(); ++k) o << (k ? ", " : "") << flit(in(k, t));
    o << "},\n";
  }
  o << "};\n\n#endif /* SNN_BENCH_INPUTS_H */\n";
  return o.str();
}

// ------------------------------------------------------------------------------------------------ README

// The Teensy 4.0 pins of a hardware UART (check_options accepts Serial1 to Serial7).
std::string uart_pins(const std::string& serial) {
  static const char* pins[] = {"0 RX / 1 TX",   "7 RX / 8 TX",   "15 RX / 14 TX", "16 RX / 17 TX",
                               "21 RX / 20 TX", "25 RX / 24 TX", "28 RX / 29 TX"};
  return pins[serial.back() - '1'];
}

std::string readme(const NetworkParams& p, const GenerateOptions& opt) {
  std::string layers;
  for (auto& l : p.layers) layers += (layers.empty() ? "" : " ") + l.name + " " + std::to_string(l.size());
  return fill("README.md.in", {{"SKETCH", opt.sketch},
                               {"SERIAL", opt.serial},
                               {"PINS", uart_pins(opt.serial)},
                               {"MODEL_NAME", p.name},
                               {"MODEL_VERSION", std::to_string(p.version)},
                               {"LAYERS", layers},
                               {"PRIME_STEPS", std::to_string(snn::kTakeoffPrimeSteps)},
                               {"INTEGRATORS", std::to_string(p.layers.back().integrator_count())}});
}

}  // namespace

std::string sketch_dir(const GenerateOptions& options) {
  return options.sketch;
}

const std::vector<std::string>& cortex_m7_flags() {
  static const std::vector<std::string> f = {
      "-mcpu=cortex-m7", "-mfpu=fpv5-d16", "-mfloat-abi=hard", "-mthumb", "-O2", "-ffp-contract=off"};
  return f;
}

std::vector<GeneratedFile> generate_project(const NetworkParams& p, const GenerateOptions& opt) {
  check_options(opt);
  check_deployable(p);
  const std::string s = opt.sketch + "/";
  const std::map<std::string, std::string> banner = {{"BANNER", generated_banner(p)}};
  return {
      {"README.md", readme(p, opt)},
      {"platformio.ini", fill("platformio.ini.in", {{"SKETCH", opt.sketch}})},
      {s + opt.sketch + ".ino",
       fill("sketch.ino.in", {{"BANNER", generated_banner(p)}, {"SERIAL", opt.serial}})},
      {s + "snn_net.h", net_h(p)},
      {s + "snn_net.c", net_c(p)},
      {s + "snn_deck.h", fill("snn_deck.h.in", banner)},
      {s + "snn_deck.c", deck_c(p)},
      {s + "deck_uart.h", std::string(template_text("deck_uart.h"))},
      {"bench/snn_dense.h", fill("snn_dense.h.in", banner)},
      {"bench/snn_dense.c", dense_c(p)},
      {"bench/bench_inputs.h", bench_inputs_h(p, opt)},
      {"bench/bench_main.c", fill("bench_main.c.in", {})},
      {"bench/startup.c", fill("startup.c.in", {})},
      {"bench/mps2_an500.ld", fill("mps2_an500.ld.in", {})},
  };
}

std::vector<std::string> write_project(const NetworkParams& p, const std::string& dir,
                                       const GenerateOptions& opt) {
  const auto files = generate_project(p, opt);
  std::vector<std::string> written;
  for (const auto& f : files) {
    const std::filesystem::path path = std::filesystem::path(dir) / f.path;
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    files::write_file_atomically(path.string(), f.text);
    written.push_back(path.string());
  }
  return written;
}

}  // namespace snnpilot::deploy
