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
#include <set>
#include <sstream>

namespace snnpilot::snn {

using namespace blob_format;

namespace {

using Bytes = std::span<const std::uint8_t>;

std::uint16_t get_u16(Bytes b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
std::uint32_t get_u32(Bytes b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::uint64_t get_u64(Bytes b, std::size_t at) {
  return static_cast<std::uint64_t>(get_u32(b, at)) | (static_cast<std::uint64_t>(get_u32(b, at + 4)) << 32);
}
void put_u16(std::vector<std::uint8_t>& o, std::size_t at, std::uint16_t v) {
  o[at] = static_cast<std::uint8_t>(v);
  o[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::vector<std::uint8_t>& o, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) o[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
void put_u64(std::vector<std::uint8_t>& o, std::size_t at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) o[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
std::uint64_t round_up(std::uint64_t n, std::uint64_t a) {
  return (n + a - 1) / a * a;
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::string hex_bytes(Bytes b, std::size_t n) {
  std::string s;
  char buf[4];
  for (std::size_t k = 0; k < n && k < b.size(); ++k) {
    std::snprintf(buf, sizeof buf, k ? " %02x" : "%02x", b[k]);
    s += buf;
  }
  return s;
}

std::string shape_str(const std::vector<std::uint32_t>& shape) {
  std::string s;
  for (std::size_t k = 0; k < shape.size(); ++k) {
    if (k) s += "×";
    s += std::to_string(shape[k]);
  }
  return s.empty() ? "scalar" : s;
}

bool valid_name_char(std::uint8_t c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
}

// Reads a NUL-padded text field; false when it has no NUL, a non-allowed byte, or bytes after the NUL.
bool read_padded_text(Bytes b, std::size_t at, std::size_t size, bool name_chars, std::string& out) {
  out.clear();
  std::size_t k = 0;
  for (; k < size && b[at + k] != 0; ++k) {
    const std::uint8_t c = b[at + k];
    if (name_chars ? !valid_name_char(c) : (c < 0x20 || c > 0x7E)) return false;
    out.push_back(static_cast<char>(c));
  }
  if (k == size) return false;  // no terminating NUL
  for (; k < size; ++k)
    if (b[at + k] != 0) return false;
  return true;
}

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

struct NamedTensor {
  std::string name;
  std::vector<std::uint32_t> shape;
  const float* data;  // row-major for matrices
  // For writing: the source (Eigen, column-major) is converted on the fly.
  const Matrix* matrix = nullptr;
  const Vector* vector = nullptr;
};

std::vector<NamedTensor> tensors_of(const NetworkParams& p) {
  std::vector<NamedTensor> t;
  auto vec = [&](const std::string& name, const Vector& v) {
    t.push_back({name, {static_cast<std::uint32_t>(v.size())}, nullptr, nullptr, &v});
  };
  auto mat = [&](const std::string& name, const Matrix& m) {
    t.push_back({name,
                 {static_cast<std::uint32_t>(m.rows()), static_cast<std::uint32_t>(m.cols())},
                 nullptr,
                 &m,
                 nullptr});
  };
  vec("input_scale", p.input_scale);
  vec("output_scale", p.output_scale);
  for (auto& l : p.layers) {
    mat(l.name + ".w_ff", l.w_ff);
    if (l.has_direct_input()) mat(l.name + ".w_in", l.w_in);
    if (l.recurrent()) mat(l.name + ".w_rec", l.w_rec);
    vec(l.name + ".leak_i", l.leak_i);
    vec(l.name + ".leak_v", l.leak_v);
    vec(l.name + ".threshold", l.threshold);
    vec(l.name + ".integrator", l.integrator);
  }
  mat("readout.w", p.readout.w);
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

}  // namespace

std::string_view to_string(BlobIssue issue) {
  switch (issue) {
    case BlobIssue::truncated:
      return "truncated";
    case BlobIssue::too_large:
      return "too large";
    case BlobIssue::bad_magic:
      return "bad magic";
    case BlobIssue::unknown_format_version:
      return "unknown format version";
    case BlobIssue::unknown_model_kind:
      return "unknown model kind";
    case BlobIssue::bad_header:
      return "bad header";
    case BlobIssue::bad_tensor_table:
      return "bad tensor table";
    case BlobIssue::truncated_tensor:
      return "truncated tensor";
    case BlobIssue::bad_layout:
      return "bad layout";
    case BlobIssue::non_finite:
      return "non-finite value";
    case BlobIssue::checksum_mismatch:
      return "checksum mismatch";
    case BlobIssue::bad_signature_section:
      return "bad signature section";
    case BlobIssue::trailing_bytes:
      return "trailing bytes";
    case BlobIssue::missing_tensor:
      return "missing tensor";
    case BlobIssue::unexpected_tensor:
      return "unexpected tensor";
    case BlobIssue::shape_mismatch:
      return "shape mismatch";
    case BlobIssue::stale_version:
      return "stale version";
  }
  return "unknown";
}

namespace {
std::string join_problems(const std::vector<BlobProblem>& problems) {
  std::string s;
  for (auto& p : problems) {
    if (!s.empty()) s += '\n';
    s += to_string(p.issue);
    s += ": ";
    s += p.message;
  }
  return s;
}
}  // namespace

BlobError::BlobError(std::string context, std::vector<BlobProblem> problems)
    : SnnError(context + ": " + join_problems(problems)), problems_(std::move(problems)) {}

bool BlobError::has(BlobIssue issue) const {
  for (auto& p : problems_)
    if (p.issue == issue) return true;
  return false;
}

bool BlobReport::has(BlobIssue issue) const {
  for (auto& p : problems)
    if (p.issue == issue) return true;
  return false;
}

std::string BlobReport::summary() const {
  return join_problems(problems);
}

// ---------------------------------------------------------------------------------------------- write

std::vector<BlobTensor> blob_tensors(const NetworkParams& params) {
  std::vector<BlobTensor> out;
  for (const NamedTensor& t : tensors_of(params)) {
    BlobTensor b;
    b.name = t.name;
    b.shape = t.shape;
    if (t.vector) {
      b.data.assign(t.vector->data(), t.vector->data() + t.vector->size());
    } else {
      b.data.reserve(static_cast<std::size_t>(t.matrix->size()));
      for (Eigen::Index r = 0; r < t.matrix->rows(); ++r)
        for (Eigen::Index c = 0; c < t.matrix->cols(); ++c) b.data.push_back((*t.matrix)(r, c));
    }
    out.push_back(std::move(b));
  }
  return out;
}

std::vector<std::uint8_t> write_blob(const NetworkParams& params,
                                     const std::optional<BlobSignature>& signature) {
  params.check();
  return write_blob_tensors(static_cast<std::uint16_t>(params.kind), params.version, params.name,
                            blob_tensors(params), signature);
}

std::vector<std::uint8_t> write_blob_tensors(std::uint16_t kind_code, std::uint64_t model_version,
                                             const std::string& model_name,
                                             const std::vector<BlobTensor>& tensors,
                                             const std::optional<BlobSignature>& signature) {
  if (model_name.size() >= kModelNameSize) {
    throw SnnError("model name `" + model_name + "` has " + std::to_string(model_name.size()) +
                   " bytes; a blob holds at most " + std::to_string(kModelNameSize - 1));
  }
  for (char ch : model_name) {
    if (ch < 0x20 || ch > 0x7E) throw SnnError("model name `" + model_name + "` must be printable ASCII");
  }
  if (tensors.size() > kMaxTensors) throw SnnError("at most " + std::to_string(kMaxTensors) + " tensors");
  const std::size_t table_end = kHeaderSize + tensors.size() * kTensorEntrySize;
  std::vector<std::size_t> offsets;
  std::size_t at = round_up(table_end, kDataAlign);
  for (auto& t : tensors) {
    const bool name_ok = !t.name.empty() && t.name.size() < kTensorNameSize &&
                         std::all_of(t.name.begin(), t.name.end(),
                                     [](char ch) { return valid_name_char(static_cast<std::uint8_t>(ch)); });
    if (!name_ok) throw SnnError("tensor name `" + t.name + "` must be 1-47 characters of [A-Za-z0-9_.]");
    if (t.shape.empty() || t.shape.size() > kMaxRank)
      throw SnnError("tensor `" + t.name + "`: rank must be 1-4");
    std::size_t n = 1;
    for (auto d : t.shape) n *= d;
    if (n != t.data.size() || n == 0) {
      throw SnnError("tensor `" + t.name + "`: shape " + shape_str(t.shape) + " but " +
                     std::to_string(t.data.size()) + " values");
    }
    offsets.push_back(at);
    at = round_up(at + n * sizeof(float), kDataAlign);
  }
  const std::size_t checksum_pos = at;
  std::vector<std::uint8_t> o(checksum_pos + kChecksumSize + (signature ? kSignatureSectionSize : 0), 0);
  std::memcpy(o.data(), kMagic.data(), kMagic.size());
  put_u16(o, 8, kFormatVersion);
  put_u16(o, 10, kind_code);
  put_u32(o, 12, static_cast<std::uint32_t>(tensors.size()));
  put_u64(o, 16, model_version);
  put_u64(o, 24, checksum_pos - kHeaderSize);
  std::memcpy(o.data() + 32, model_name.data(), model_name.size());
  for (std::size_t k = 0; k < tensors.size(); ++k) {
    const auto& t = tensors[k];
    const std::size_t e = kHeaderSize + k * kTensorEntrySize;
    std::memcpy(o.data() + e, t.name.data(), t.name.size());
    o[e + 48] = kDtypeFloat32;
    o[e + 49] = static_cast<std::uint8_t>(t.shape.size());
    for (std::size_t d = 0; d < t.shape.size(); ++d) put_u32(o, e + 52 + 4 * d, t.shape[d]);
    put_u64(o, e + 72, offsets[k]);
    for (std::size_t q = 0; q < t.data.size(); ++q)
      put_u32(o, offsets[k] + 4 * q, std::bit_cast<std::uint32_t>(t.data[q]));
  }
  put_u32(o, checksum_pos, crc32({o.data(), checksum_pos}));
  if (signature) {
    const std::size_t s = checksum_pos + kChecksumSize;
    std::memcpy(o.data() + s, kSignatureMagic.data(), kSignatureMagic.size());
    put_u16(o, s + 4, signature->algorithm);
    std::memcpy(o.data() + s + 8, signature->key_id.data(), signature->key_id.size());
    std::memcpy(o.data() + s + 16, signature->signature.data(), signature->signature.size());
  }
  return o;
}

// ---------------------------------------------------------------------------------------------- read

BlobReport validate_blob(std::span<const std::uint8_t> b, const NetworkParams* running) {
  BlobReport r;
  auto fail = [&](BlobIssue i, std::string m) { r.problems.push_back({i, std::move(m)}); };
  const std::uint64_t size = b.size();
  if (size > kMaxBlobBytes) {
    fail(BlobIssue::too_large, "blob is " + std::to_string(size) + " bytes, more than the " +
                                   std::to_string(kMaxBlobBytes) + " (64 MiB) a blob may have");
    return r;
  }
  if (size < kMagic.size() || std::memcmp(b.data(), kMagic.data(), kMagic.size()) != 0) {
    if (size >= kMagic.size() || (size > 0 && std::memcmp(b.data(), kMagic.data(), size) != 0)) {
      fail(BlobIssue::bad_magic,
           "first bytes are " + hex_bytes(b, kMagic.size()) +
               ", not the .snnw magic 53 4e 4e 57 0d 0a 1a 0a (\"SNNW\\r\\n\\x1a\\n\"); "
               "this is not an snnpilot parameter blob");
    } else {
      fail(BlobIssue::truncated, "blob is " + std::to_string(size) + " bytes, shorter than the " +
                                     std::to_string(kHeaderSize) + "-byte header");
    }
    return r;
  }
  if (size < kHeaderSize) {
    fail(BlobIssue::truncated, "blob is " + std::to_string(size) + " bytes, shorter than the " +
                                   std::to_string(kHeaderSize) + "-byte header");
    return r;
  }
  BlobContents c;
  c.size_bytes = b.size();
  c.format_version = get_u16(b, 8);
  c.kind_code = get_u16(b, 10);
  const std::uint32_t count = get_u32(b, 12);
  c.model_version = get_u64(b, 16);
  const std::uint64_t body_size = get_u64(b, 24);
  if (c.format_version != kFormatVersion) {
    fail(BlobIssue::unknown_format_version, "format version " + std::to_string(c.format_version) +
                                                " is unknown (this reader knows version " +
                                                std::to_string(kFormatVersion) + "); update snnpilot");
    r.contents = std::move(c);
    return r;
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
  if (count > kMaxTensors) {
    fail(BlobIssue::bad_tensor_table,
         "tensor count " + std::to_string(count) + " exceeds the limit of " + std::to_string(kMaxTensors));
    r.contents = std::move(c);
    return r;
  }
  const std::uint64_t table_end = kHeaderSize + std::uint64_t{count} * kTensorEntrySize;
  // Where the checksum is according to the header; body_size is untrusted, so compare before adding.
  const bool body_fits = body_size <= size && kHeaderSize + body_size + kChecksumSize <= size;
  const std::uint64_t checksum_pos = body_fits ? kHeaderSize + body_size : size;
  if (!body_fits) {
    fail(BlobIssue::truncated, "header declares " + std::to_string(body_size) + " bytes of tensors and a " +
                                   std::to_string(kChecksumSize) +
                                   "-byte checksum after the header, but the blob is only " +
                                   std::to_string(size) + " bytes");
  }
  if (table_end > size) {
    fail(BlobIssue::truncated, "tensor table of " + std::to_string(count) + " entries ends at byte " +
                                   std::to_string(table_end) + " but the blob is " + std::to_string(size) +
                                   " bytes");
    r.contents = std::move(c);
    return r;
  }
  if (table_end > checksum_pos) {
    fail(BlobIssue::bad_layout, "tensor table ends at byte " + std::to_string(table_end) +
                                    " beyond the declared body end " + std::to_string(checksum_pos));
    r.contents = std::move(c);
    return r;
  }
  // Tensor table. Data is canonical: each tensor at the next 16-byte boundary, in table order.
  std::uint64_t expect_at = round_up(table_end, kDataAlign);
  std::set<std::string> seen;
  bool structure_ok = true;
  for (std::uint32_t k = 0; k < count && structure_ok; ++k) {
    const std::size_t e = kHeaderSize + std::size_t{k} * kTensorEntrySize;
    BlobTensor t;
    const std::string where = "tensor table entry " + std::to_string(k);
    if (!read_padded_text(b, e, kTensorNameSize, true, t.name) || t.name.empty()) {
      fail(BlobIssue::bad_tensor_table,
           where + ": name is not 1-47 characters of [A-Za-z0-9_.] padded with NUL");
      structure_ok = false;
      break;
    }
    const std::string tn = "tensor `" + t.name + "`";
    if (!seen.insert(t.name).second) {
      fail(BlobIssue::bad_tensor_table, tn + " appears twice in the table");
      structure_ok = false;
      break;
    }
    const std::uint8_t dtype = b[e + 48];
    const std::uint8_t rank = b[e + 49];
    if (dtype != kDtypeFloat32) {
      fail(BlobIssue::bad_tensor_table, tn + ": dtype " + std::to_string(dtype) + " is not float32 (1)");
      structure_ok = false;
      break;
    }
    if (rank < 1 || rank > kMaxRank || get_u16(b, e + 50) != 0 || get_u32(b, e + 68) != 0) {
      fail(BlobIssue::bad_tensor_table, tn + ": rank " + std::to_string(rank) + " not in 1-" +
                                            std::to_string(kMaxRank) + " or reserved bytes not zero");
      structure_ok = false;
      break;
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
                                            " is empty, has unused dimensions set, "
                                            "or exceeds " +
                                            std::to_string(kMaxTensorElements) + " elements");
      structure_ok = false;
      break;
    }
    const std::uint64_t offset = get_u64(b, e + 72);
    if (offset != expect_at) {
      fail(BlobIssue::bad_layout, tn + ": data offset " + std::to_string(offset) +
                                      " but the next 16-byte aligned "
                                      "position after the previous tensor is " +
                                      std::to_string(expect_at));
      structure_ok = false;
      break;
    }
    const std::uint64_t end = offset + elements * sizeof(float);
    if (end > size) {
      fail(BlobIssue::truncated_tensor, tn + " (" + shape_str(t.shape) + ", " + std::to_string(elements * 4) +
                                            " bytes) needs bytes " + std::to_string(offset) + "-" +
                                            std::to_string(end) + " but the blob ends at " +
                                            std::to_string(size));
      structure_ok = false;
      break;
    }
    if (end > checksum_pos) {
      fail(BlobIssue::bad_layout, tn + " data ends at byte " + std::to_string(end) +
                                      ", beyond the body end " + std::to_string(checksum_pos) +
                                      " the header declares");
      structure_ok = false;
      break;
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
      fail(BlobIssue::non_finite, tn + " holds " + std::to_string(bad) +
                                      " non-finite value(s); the first is " +
                                      (std::isnan(t.data[first_bad]) ? "NaN" : "Inf") + " at [" + idx +
                                      "]; retrain or re-export the weights");
    }
    expect_at = round_up(end, kDataAlign);
    c.tensors.push_back(std::move(t));
  }
  if (structure_ok && body_fits && expect_at != checksum_pos) {
    fail(BlobIssue::bad_layout, "tensors end at byte " + std::to_string(expect_at) +
                                    " but the header puts the checksum at " + std::to_string(checksum_pos));
    structure_ok = false;
  }
  if (body_fits) {
    const std::size_t cp = static_cast<std::size_t>(checksum_pos);
    c.stored_checksum = get_u32(b, cp);
    c.computed_checksum = crc32(b.first(cp));
    c.signed_size = cp + kChecksumSize;
    if (c.stored_checksum != c.computed_checksum) {
      fail(BlobIssue::checksum_mismatch, "stored CRC-32 " + hex32(c.stored_checksum) +
                                             " but the bytes give " + hex32(c.computed_checksum) +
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
        fail(BlobIssue::bad_signature_section,
             "signature algorithm " + std::to_string(sig.algorithm) +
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
  if (structure_ok && body_fits && c.kind && r.problems.empty()) {
    to_params(c, r);
    if (r.params && running) {
      try {
        running->check_same_shapes(*r.params);
      } catch (const ShapeError& e) {
        fail(BlobIssue::shape_mismatch, e.what());
        r.params.reset();
      }
      if (r.params && r.params->version <= running->version) {
        fail(BlobIssue::stale_version, "model version " + std::to_string(r.params->version) +
                                           " is not newer than the running version " +
                                           std::to_string(running->version));
        r.params.reset();
      }
    }
  }
  r.contents = std::move(c);
  return r;
}

NetworkParams read_blob(std::span<const std::uint8_t> bytes, const NetworkParams* running) {
  BlobReport r = validate_blob(bytes, running);
  if (!r.ok() || !r.params) throw BlobError("blob", std::move(r.problems));
  return std::move(*r.params);
}

std::span<const std::uint8_t> signed_bytes(std::span<const std::uint8_t> blob) {
  if (blob.size() < kHeaderSize || std::memcmp(blob.data(), kMagic.data(), kMagic.size()) != 0)
    throw BlobError("blob", {{BlobIssue::bad_magic, "not a .snnw blob"}});
  const std::uint64_t body = get_u64(blob, 24);
  if (body > blob.size() || kHeaderSize + body + kChecksumSize > blob.size())
    throw BlobError("blob", {{BlobIssue::truncated, "the blob ends before its checksum"}});
  return blob.first(static_cast<std::size_t>(kHeaderSize + body + kChecksumSize));
}

std::vector<std::uint8_t> attach_signature(std::span<const std::uint8_t> blob,
                                           const BlobSignature& signature) {
  const auto covered = signed_bytes(blob);
  std::vector<std::uint8_t> o(covered.begin(), covered.end());
  o.resize(covered.size() + kSignatureSectionSize, 0);
  const std::size_t s = covered.size();
  std::memcpy(o.data() + s, kSignatureMagic.data(), kSignatureMagic.size());
  put_u16(o, s + 4, signature.algorithm);
  std::memcpy(o.data() + s + 8, signature.key_id.data(), signature.key_id.size());
  std::memcpy(o.data() + s + 16, signature.signature.data(), signature.signature.size());
  return o;
}

// ---------------------------------------------------------------------------------------------- files

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  const std::string cap = std::to_string(kMaxBlobBytes) + " bytes (64 MiB) a blob may have";
  const auto too_large = [&](std::uint64_t n) {
    return SnnError("`" + path + "` is " + std::to_string(n) + " bytes, more than the " + cap +
                    ": not read (is it a blob?)");
  };
  // Only a regular file is read (snnpilot::files::check_input_file's rule; this runtime has no dependency
  // on common/): a directory loses nothing but the reader's time, a device or pipe may never end.
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw SnnError("`" + path + "`: no such file (expected a blob)");
  if (std::filesystem::is_directory(st)) throw SnnError("`" + path + "` is a directory, not a blob");
  if (!std::filesystem::is_regular_file(st))
    throw SnnError("`" + path +
                   "` is not a regular file (a device, pipe or socket, which may never end): a blob is read "
                   "from a file");
  std::uintmax_t known = 0;  // the file's size: refused unread when too large, else reserved
  if (const auto n = std::filesystem::file_size(path, ec); !ec) {
    if (n > kMaxBlobBytes) throw too_large(n);
    known = n;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SnnError("cannot open `" + path + "` for reading: " + std::strerror(errno));
  // Read at most one byte past the cap: a device or pipe that never ends is refused, not read forever.
  std::vector<std::uint8_t> bytes;
  constexpr std::size_t kChunk = 1 << 16;
  bytes.reserve(static_cast<std::size_t>(known) + kChunk);
  while (f) {
    const std::size_t at = bytes.size();
    if (at > kMaxBlobBytes)
      throw SnnError("`" + path + "` goes on past the " + cap + ": not read further (is it a blob?)");
    bytes.resize(at + kChunk);
    f.read(reinterpret_cast<char*>(bytes.data() + at), static_cast<std::streamsize>(kChunk));
    bytes.resize(at + static_cast<std::size_t>(f.gcount()));
  }
  if (f.bad()) throw SnnError("error reading `" + path + "`");
  if (bytes.size() > kMaxBlobBytes) throw too_large(bytes.size());
  return bytes;
}

void write_file_bytes(const std::string& path, std::span<const std::uint8_t> bytes) {
  // Write a sibling and rename, so a reader never sees half a blob.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw SnnError("cannot open `" + tmp + "` for writing: " + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f) throw SnnError("error writing `" + tmp + "`");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw SnnError("cannot rename `" + tmp + "` to `" + path + "`: " + std::strerror(errno));
}

NetworkParams load_blob_file(const std::string& path) {
  const auto bytes = read_file_bytes(path);
  BlobReport r = validate_blob(bytes);
  if (!r.ok() || !r.params) throw BlobError("`" + path + "`", std::move(r.problems));
  return std::move(*r.params);
}

void save_blob_file(const std::string& path, const NetworkParams& params) {
  write_file_bytes(path, write_blob(params));
}

}  // namespace snnpilot::snn
