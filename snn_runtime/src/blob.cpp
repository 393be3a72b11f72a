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
#include "snnpilot/common/enum_names.hpp"

namespace snnpilot::snn {

using namespace blob_format;
using namespace blob_bytes;

namespace {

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

constexpr EnumName<BlobIssue> kBlobIssueNames[] = {
    {BlobIssue::truncated, "truncated"},
    {BlobIssue::too_large, "too large"},
    {BlobIssue::bad_magic, "bad magic"},
    {BlobIssue::unknown_format_version, "unknown format version"},
    {BlobIssue::unknown_model_kind, "unknown model kind"},
    {BlobIssue::bad_header, "bad header"},
    {BlobIssue::bad_tensor_table, "bad tensor table"},
    {BlobIssue::truncated_tensor, "truncated tensor"},
    {BlobIssue::bad_layout, "bad layout"},
    {BlobIssue::non_finite, "non-finite value"},
    {BlobIssue::checksum_mismatch, "checksum mismatch"},
    {BlobIssue::bad_signature_section, "bad signature section"},
    {BlobIssue::trailing_bytes, "trailing bytes"},
    {BlobIssue::missing_tensor, "missing tensor"},
    {BlobIssue::unexpected_tensor, "unexpected tensor"},
    {BlobIssue::shape_mismatch, "shape mismatch"},
    {BlobIssue::stale_version, "stale version"},
};

}  // namespace

std::string_view to_string(BlobIssue issue) {
  return name_of(kBlobIssueNames, issue, "unknown");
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
