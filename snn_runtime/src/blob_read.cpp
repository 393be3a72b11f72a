// Reading a .snnw blob: every check of the format, each problem named with its values, then the
// network parameters (blob.hpp validate_blob, read_blob).
#include "snnpilot/snn/blob.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "blob_bytes.hpp"

namespace snnpilot::snn {

using namespace blob_format;
using namespace blob_bytes;

namespace {

// The tensors of a kind, in canonical order, with the shape each must have given the layer sizes.
struct ExpectedTensor {
  std::string name;
  int layer;  // -1: network level
  const char* what;
  bool optional = false;  // a network may go without it (LayerSpec::direct_input_optional)
};

std::vector<ExpectedTensor> expected_tensors(const NetworkSpec& sp) {
  std::vector<ExpectedTensor> t{{"input_scale", -1, ""}, {"output_scale", -1, ""}};
  for (std::size_t l = 0; l < sp.layers.size(); ++l) {
    const auto& ls = sp.layers[l];
    const int li = static_cast<int>(l);
    t.push_back({ls.name + ".w_ff", li, "w_ff"});
    if (ls.direct_inputs > 0) t.push_back({ls.name + ".w_in", li, "w_in", ls.direct_input_optional});
    if (ls.recurrent) t.push_back({ls.name + ".w_rec", li, "w_rec"});
    t.push_back({ls.name + ".leak_i", li, "leak_i"});
    t.push_back({ls.name + ".leak_v", li, "leak_v"});
    t.push_back({ls.name + ".threshold", li, "threshold"});
    t.push_back({ls.name + ".integrator", li, "integrator"});
  }
  t.push_back({"readout.w", -1, ""});
  return t;
}

// Builds params from the parsed tensors (the blob's structure is already known to be sound).
void to_params(const BlobContents& c, BlobReport& r) {
  const NetworkSpec& sp = network_spec(*c.kind);
  std::map<std::string, const BlobTensor*> by_name;
  for (auto& t : c.tensors) by_name[t.name] = &t;
  const auto expected = expected_tensors(sp);
  std::set<std::string> expected_names;
  bool missing = false;
  for (auto& e : expected) {
    expected_names.insert(e.name);
    if (!by_name.count(e.name) && !e.optional) {
      r.problems.push_back({BlobIssue::missing_tensor, "tensor `" + e.name + "` is missing; a " +
                                                           std::string(to_string(*c.kind)) +
                                                           " blob needs it (re-export the model)"});
      missing = true;
    }
  }
  for (auto& t : c.tensors) {
    if (!expected_names.count(t.name)) {
      r.problems.push_back({BlobIssue::unexpected_tensor, "tensor `" + t.name + "` (" + shape_str(t.shape) +
                                                              ") is not part of a " +
                                                              std::string(to_string(*c.kind)) + " network"});
      missing = true;
    }
  }
  if (missing) return;
  bool rank_ok = true;
  auto vec = [&](const std::string& name, Vector& out) {
    const BlobTensor& t = *by_name[name];
    if (t.shape.size() != 1) {
      r.problems.push_back({BlobIssue::shape_mismatch,
                            "tensor `" + name + "` is " + shape_str(t.shape) + " but must be a vector"});
      rank_ok = false;
      return;
    }
    out = Eigen::Map<const Vector>(t.data.data(), static_cast<Eigen::Index>(t.data.size()));
  };
  auto mat = [&](const std::string& name, Matrix& out) {
    const BlobTensor& t = *by_name[name];
    if (t.shape.size() != 2) {
      r.problems.push_back({BlobIssue::shape_mismatch, "tensor `" + name + "` is " + shape_str(t.shape) +
                                                           " but must be a matrix (rows×cols)"});
      rank_ok = false;
      return;
    }
    using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    out = Eigen::Map<const RowMajor>(t.data.data(), t.shape[0], t.shape[1]);
  };
  NetworkParams p;
  p.kind = *c.kind;
  p.name = c.model_name;
  p.version = c.model_version;
  vec("input_scale", p.input_scale);
  vec("output_scale", p.output_scale);
  for (auto& ls : sp.layers) {
    LifLayerParams l;
    l.name = ls.name;
    mat(ls.name + ".w_ff", l.w_ff);
    if (by_name.count(ls.name + ".w_in")) mat(ls.name + ".w_in", l.w_in);
    if (ls.recurrent) mat(ls.name + ".w_rec", l.w_rec);
    vec(ls.name + ".leak_i", l.leak_i);
    vec(ls.name + ".leak_v", l.leak_v);
    vec(ls.name + ".threshold", l.threshold);
    vec(ls.name + ".integrator", l.integrator);
    p.layers.push_back(std::move(l));
  }
  mat("readout.w", p.readout.w);
  if (!rank_ok) return;
  try {
    p.check();
  } catch (const ShapeError& e) {
    r.problems.push_back({BlobIssue::shape_mismatch, e.what()});
    return;
  }
  r.params = std::move(p);
}

// The problems found so far: each check adds to them and says whether reading can go on.
struct Problems {
  std::vector<BlobProblem>& list;
  void operator()(BlobIssue i, std::string m) const { list.push_back({i, std::move(m)}); }
};

// Size, magic and the header's length. False: nothing more can be read.
bool check_prefix(Bytes b, const Problems& fail) {
  const std::uint64_t size = b.size();
  if (size > kMaxBlobBytes) {
    fail(BlobIssue::too_large, "blob is " + std::to_string(size) + " bytes, more than the " +
                                   std::to_string(kMaxBlobBytes) + " (64 MiB) a blob may have");
    return false;
  }
  const bool short_prefix =
      size < kMagic.size() && (size == 0 || std::memcmp(b.data(), kMagic.data(), size) == 0);
  if (size < kMagic.size() || std::memcmp(b.data(), kMagic.data(), kMagic.size()) != 0) {
    if (!short_prefix) {
      fail(BlobIssue::bad_magic,
           "first bytes are " + hex_bytes(b, kMagic.size()) +
               ", not the .snnw magic 53 4e 4e 57 0d 0a 1a 0a (\"SNNW\\r\\n\\x1a\\n\"); "
               "this is not an snnpilot parameter blob");
      return false;
    }
  }
  if (size < kHeaderSize) {
    fail(BlobIssue::truncated, "blob is " + std::to_string(size) + " bytes, shorter than the " +
                                   std::to_string(kHeaderSize) + "-byte header");
    return false;
  }
  return true;
}

// Where the header puts the tensor table, the body and the checksum.
struct Layout {
  std::uint32_t count = 0;
  std::uint64_t table_end = 0;
  bool body_fits = false;          // the declared body and checksum lie inside the blob
  std::uint64_t checksum_pos = 0;  // the declared checksum's byte (the blob's end when it does not fit)
};

// The header's fields into `c` and the layout they declare. False: the tensor table cannot be read.
bool read_header(Bytes b, BlobContents& c, Layout& l, const Problems& fail) {
  const std::uint64_t size = b.size();
  c.size_bytes = b.size();
  c.format_version = get_u16(b, 8);
  c.kind_code = get_u16(b, 10);
  l.count = get_u32(b, 12);
  c.model_version = get_u64(b, 16);
  const std::uint64_t body_size = get_u64(b, 24);
  if (c.format_version != kFormatVersion) {
    fail(BlobIssue::unknown_format_version, "format version " + std::to_string(c.format_version) +
                                                " is unknown (this reader knows version " +
                                                std::to_string(kFormatVersion) + "); update snnpilot");
    return false;
  }
  if (c.kind_code >= 1 && c.kind_code <= 3) {
    c.kind = static_cast<NetworkKind>(c.kind_code);
  } else {
    fail(BlobIssue::unknown_model_kind,
         "model kind " + std::to_string(c.kind_code) + " is unknown (1 estimator, 2 controller, 3 merged)");
  }
  if (!read_padded_text(b, 32, kModelNameSize, false, c.model_name)) {
    fail(BlobIssue::bad_header, "model name (bytes 32-63) is not NUL-terminated printable ASCII");
  }
  if (l.count > kMaxTensors) {
    fail(BlobIssue::bad_tensor_table,
         "tensor count " + std::to_string(l.count) + " exceeds the limit of " + std::to_string(kMaxTensors));
    return false;
  }
  l.table_end = kHeaderSize + std::uint64_t{l.count} * kTensorEntrySize;
  // Where the checksum is according to the header; body_size is untrusted, so compare before adding.
  l.body_fits = body_size <= size && kHeaderSize + body_size + kChecksumSize <= size;
  l.checksum_pos = l.body_fits ? kHeaderSize + body_size : size;
  if (!l.body_fits) {
    fail(BlobIssue::truncated, "header declares " + std::to_string(body_size) + " bytes of tensors and a " +
                                   std::to_string(kChecksumSize) +
                                   "-byte checksum after the header, but the blob is only " +
                                   std::to_string(size) + " bytes");
  }
  if (l.table_end > size) {
    fail(BlobIssue::truncated, "tensor table of " + std::to_string(l.count) + " entries ends at byte " +
                                   std::to_string(l.table_end) + " but the blob is " + std::to_string(size) +
                                   " bytes");
    return false;
  }
  if (l.table_end > l.checksum_pos) {
    fail(BlobIssue::bad_layout, "tensor table ends at byte " + std::to_string(l.table_end) +
                                    " beyond the declared body end " + std::to_string(l.checksum_pos));
    return false;
  }
  return true;
}

// Entry k of the tensor table and its data, which must start at `expect_at` (canonical layout: each
// tensor at the next 16-byte boundary, in table order); `expect_at` moves past it. Empty: the table's
// structure is broken and the walk stops. Non-finite values are a problem but keep the tensor.
std::optional<BlobTensor> read_tensor(Bytes b, std::uint32_t k, const Layout& l, std::uint64_t& expect_at,
                                      std::set<std::string>& seen, const Problems& fail) {
  const std::size_t e = kHeaderSize + std::size_t{k} * kTensorEntrySize;
  BlobTensor t;
  if (!read_padded_text(b, e, kTensorNameSize, true, t.name) || t.name.empty()) {
    fail(BlobIssue::bad_tensor_table, "tensor table entry " + std::to_string(k) +
                                          ": name is not 1-47 characters of [A-Za-z0-9_.] padded with NUL");
    return std::nullopt;
  }
  const std::string tn = "tensor `" + t.name + "`";
  if (!seen.insert(t.name).second) {
    fail(BlobIssue::bad_tensor_table, tn + " appears twice in the table");
    return std::nullopt;
  }
  const std::uint8_t dtype = b[e + 48];
  const std::uint8_t rank = b[e + 49];
  if (dtype != kDtypeFloat32) {
    fail(BlobIssue::bad_tensor_table, tn + ": dtype " + std::to_string(dtype) + " is not float32 (1)");
    return std::nullopt;
  }
  if (rank < 1 || rank > kMaxRank || get_u16(b, e + 50) != 0 || get_u32(b, e + 68) != 0) {
    fail(BlobIssue::bad_tensor_table, tn + ": rank " + std::to_string(rank) + " not in 1-" +
                                          std::to_string(kMaxRank) + " or reserved bytes not zero");
    return std::nullopt;
  }
  std::uint64_t elements = 1;
  bool dims_ok = true;
  for (std::uint32_t d = 0; d < kMaxRank; ++d) {
    const std::uint32_t dim = get_u32(b, e + 52 + 4 * d);
    if (d < rank) {
      if (dim == 0 || dim > kMaxTensorElements) dims_ok = false;
      t.shape.push_back(dim);
      if (elements <= kMaxTensorElements) elements *= dim;  // both ≤ 2^26: no overflow
      if (elements > kMaxTensorElements) dims_ok = false;
    } else if (dim != 0) {
      dims_ok = false;
    }
  }
  if (!dims_ok) {
    fail(BlobIssue::bad_tensor_table, tn + ": shape " + shape_str(t.shape) +
                                          " is empty, has unused dimensions set, or exceeds " +
                                          std::to_string(kMaxTensorElements) + " elements");
    return std::nullopt;
  }
  const std::uint64_t offset = get_u64(b, e + 72);
  if (offset != expect_at) {
    fail(BlobIssue::bad_layout, tn + ": data offset " + std::to_string(offset) +
                                    " but the next 16-byte aligned position after the previous tensor is " +
                                    std::to_string(expect_at));
    return std::nullopt;
  }
  const std::uint64_t end = offset + elements * sizeof(float);
  if (end > b.size()) {
    fail(BlobIssue::truncated_tensor, tn + " (" + shape_str(t.shape) + ", " + std::to_string(elements * 4) +
                                          " bytes) needs bytes " + std::to_string(offset) + "-" +
                                          std::to_string(end) + " but the blob ends at " +
                                          std::to_string(b.size()));
    return std::nullopt;
  }
  if (end > l.checksum_pos) {
    fail(BlobIssue::bad_layout, tn + " data ends at byte " + std::to_string(end) + ", beyond the body end " +
                                    std::to_string(l.checksum_pos) + " the header declares");
    return std::nullopt;
  }
  t.offset = static_cast<std::size_t>(offset);
  t.data.resize(static_cast<std::size_t>(elements));
  std::size_t bad = 0;
  std::size_t first_bad = 0;
  for (std::size_t q = 0; q < t.data.size(); ++q) {
    const float f = std::bit_cast<float>(get_u32(b, t.offset + 4 * q));
    if (!std::isfinite(f)) {
      if (!bad) first_bad = q;
      ++bad;
    }
    t.data[q] = f;
  }
  if (bad) {
    std::string idx = std::to_string(first_bad);
    if (t.shape.size() == 2)
      idx = std::to_string(first_bad / t.shape[1]) + ", " + std::to_string(first_bad % t.shape[1]);
    fail(BlobIssue::non_finite, tn + " holds " + std::to_string(bad) + " non-finite value(s); the first is " +
                                    (std::isnan(t.data[first_bad]) ? "NaN" : "Inf") + " at [" + idx +
                                    "]; retrain or re-export the weights");
  }
  expect_at = round_up(end, kDataAlign);
  return t;
}

// The checksum at `checksum_pos` and what follows it: nothing, or the signature section.
void read_trailer(Bytes b, std::size_t checksum_pos, BlobContents& c, const Problems& fail) {
  c.stored_checksum = get_u32(b, checksum_pos);
  c.computed_checksum = crc32(b.first(checksum_pos));
  c.signed_size = checksum_pos + kChecksumSize;
  if (c.stored_checksum != c.computed_checksum) {
    fail(BlobIssue::checksum_mismatch, "stored CRC-32 " + hex32(c.stored_checksum) + " but the bytes give " +
                                           hex32(c.computed_checksum) +
                                           "; the blob is corrupted: copy or export it again");
  }
  const std::size_t rest = b.size() - c.signed_size;
  if (rest == kSignatureSectionSize &&
      std::memcmp(b.data() + c.signed_size, kSignatureMagic.data(), kSignatureMagic.size()) == 0) {
    const std::size_t s = c.signed_size;
    BlobSignature sig;
    sig.algorithm = get_u16(b, s + 4);
    std::memcpy(sig.key_id.data(), b.data() + s + 8, sig.key_id.size());
    std::memcpy(sig.signature.data(), b.data() + s + 16, sig.signature.size());
    if (sig.algorithm != BlobSignature::kEd25519 || get_u16(b, s + 6) != 0) {
      fail(BlobIssue::bad_signature_section, "signature algorithm " + std::to_string(sig.algorithm) +
                                                 " is unknown (1 = Ed25519) or reserved bytes are not zero");
    } else {
      c.signature = sig;
    }
  } else if (rest != 0) {
    fail(BlobIssue::trailing_bytes, std::to_string(rest) + " bytes follow the checksum; only an " +
                                        std::to_string(kSignatureSectionSize) +
                                        "-byte signature section (\"SSIG\") may");
  }
}

// A valid blob's parameters against the running network's: the same shapes and a newer version.
void check_against_running(BlobReport& r, const NetworkParams& running, const Problems& fail) {
  try {
    running.check_same_shapes(*r.params);
  } catch (const ShapeError& e) {
    fail(BlobIssue::shape_mismatch, e.what());
    r.params.reset();
    return;
  }
  if (r.params->version <= running.version) {
    fail(BlobIssue::stale_version, "model version " + std::to_string(r.params->version) +
                                       " is not newer than the running version " +
                                       std::to_string(running.version));
    r.params.reset();
  }
}

}  // namespace

BlobReport validate_blob(std::span<const std::uint8_t> b, const NetworkParams* running) {
  BlobReport r;
  const Problems fail{r.problems};
  if (!check_prefix(b, fail)) return r;
  BlobContents c;
  Layout l;
  if (!read_header(b, c, l, fail)) {
    r.contents = std::move(c);
    return r;
  }
  std::uint64_t expect_at = round_up(l.table_end, kDataAlign);
  std::set<std::string> seen;
  bool structure_ok = true;
  for (std::uint32_t k = 0; k < l.count && structure_ok; ++k) {
    auto t = read_tensor(b, k, l, expect_at, seen, fail);
    structure_ok = t.has_value();
    if (t) c.tensors.push_back(std::move(*t));
  }
  if (structure_ok && l.body_fits && expect_at != l.checksum_pos) {
    fail(BlobIssue::bad_layout, "tensors end at byte " + std::to_string(expect_at) +
                                    " but the header puts the checksum at " + std::to_string(l.checksum_pos));
    structure_ok = false;
  }
  if (l.body_fits) read_trailer(b, static_cast<std::size_t>(l.checksum_pos), c, fail);
  if (structure_ok && l.body_fits && c.kind && r.problems.empty()) {
    to_params(c, r);
    if (r.params && running) check_against_running(r, *running, fail);
  }
  r.contents = std::move(c);
  return r;
}

NetworkParams read_blob(std::span<const std::uint8_t> bytes, const NetworkParams* running) {
  BlobReport r = validate_blob(bytes, running);
  if (!r.ok() || !r.params) throw BlobError("blob", std::move(r.problems));
  return std::move(*r.params);
}

}  // namespace snnpilot::snn
