// Checkpoint files (see checkpoint.h; format in docs/results-format.md).
#include "core/sim/checkpoint.h"

#include "core/error.h"
#include "core/io/results_writer.h"
#include "core/io/scene_loader.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#ifndef IW_BUILD_TYPE
#define IW_BUILD_TYPE "unknown"
#endif

namespace iw {
namespace {

constexpr char kMagic[8] = {'I', 'W', 'C', 'H', 'E', 'C', 'K', '\n'};
constexpr std::uint32_t kFormatVersion = 4;

std::string compiler_id() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown compiler";
#endif
}

}  // namespace

void put_position(CheckpointWriter& out, const ResultsPosition* p) {
  out.tag("results_position");
  out.put(p != nullptr);
  if (p == nullptr) return;
  out.put(p->snapshots);
  out.put(p->disc_snapshots);
  out.put(p->discs_written);
  out.put(p->dem_energy_started);
  out.put<std::uint64_t>(p->dem_energy_names.size());
  for (const auto& n : p->dem_energy_names) out.put(n);
  out.put<std::uint64_t>(p->series.size());
  for (const auto& [name, rows] : p->series) {
    out.put(name);
    out.put(rows);
  }
}

bool get_position(CheckpointReader& in, ResultsPosition& p) {
  in.tag("results_position");
  bool present = false;
  in.get(present);
  if (!present) return false;
  in.get(p.snapshots);
  in.get(p.disc_snapshots);
  in.get(p.discs_written);
  in.get(p.dem_energy_started);
  p.dem_energy_names.resize(in.count(8));
  for (auto& n : p.dem_energy_names) in.get(n);
  p.series.resize(in.count(16));
  for (auto& [name, rows] : p.series) {
    in.get(name);
    in.get(rows);
  }
  return true;
}

std::string checkpoint_build_id() {
  return std::string("impactwall ") + IW_VERSION + ", " + compiler_id() + ", " + IW_BUILD_TYPE;
}

void write_checkpoint(const std::string& path, const CheckpointHeader& h,
                      const std::string& state) {
  CheckpointWriter out;
  out.put(h.build);
  out.put(h.scene_sha256);
  out.put(h.scene_path);
  out.put(h.scene_dir);
  out.put(h.scene_text);
  out.put<std::uint64_t>(h.overrides.size());
  for (const auto& o : h.overrides) out.put(o);
  out.put(h.kind);
  out.put(h.time);
  out.put(state);
  std::string body = out.take();
  const std::string digest = sha256_hex(body);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError(tmp + ": cannot write the checkpoint");
    f.write(kMagic, sizeof kMagic);
    const std::uint32_t version = kFormatVersion;
    f.write(reinterpret_cast<const char*>(&version), sizeof version);
    const std::uint64_t length = body.size();
    f.write(reinterpret_cast<const char*>(&length), sizeof length);
    f.write(body.data(), static_cast<std::streamsize>(body.size()));
    f.write(digest.data(), static_cast<std::streamsize>(digest.size()));
    f.close();
    if (!f) throw InputError(tmp + ": cannot write the checkpoint (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot rename the checkpoint into place: " + ec.message());
}

std::pair<CheckpointHeader, CheckpointReader> read_checkpoint(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": no checkpoint (a run writes it only when stopped by Ctrl-C or "
                     "SIGTERM; a run that ended, or one killed outright, has none)");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot read the checkpoint");
  std::ostringstream all;
  all << f.rdbuf();
  const std::string data = all.str();
  const std::size_t head = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  if (data.size() < sizeof kMagic || data.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw InputError(path + ": not an impactwall checkpoint (no IWCHECK header)");
  if (data.size() < head)
    throw InputError(path + ": the checkpoint is truncated (" + std::to_string(data.size()) +
                     " bytes, shorter than its header)");
  std::uint32_t version = 0;
  std::memcpy(&version, data.data() + sizeof kMagic, sizeof version);
  if (version != kFormatVersion)
    throw InputError(path + ": checkpoint format version " + std::to_string(version) +
                     ", this build reads version " + std::to_string(kFormatVersion));
  std::uint64_t length = 0;
  std::memcpy(&length, data.data() + sizeof kMagic + sizeof version, sizeof length);
  const std::size_t digest_size = 64;
  if (data.size() != head + length + digest_size)
    throw InputError(path + ": the checkpoint is truncated or has extra bytes (" +
                     std::to_string(data.size()) + " bytes, its header says " +
                     std::to_string(head + length + digest_size) + ")");
  std::string body = data.substr(head, length);
  if (sha256_hex(body) != data.substr(head + length))
    throw InputError(path + ": the checkpoint is damaged (its SHA-256 does not match)");
  CheckpointReader in(std::move(body), path);
  CheckpointHeader h;
  in.get(h.build);
  in.get(h.scene_sha256);
  in.get(h.scene_path);
  in.get(h.scene_dir);
  in.get(h.scene_text);
  const std::uint64_t n = in.count(8);
  for (std::uint64_t k = 0; k < n; ++k) {
    std::string o;
    in.get(o);
    h.overrides.push_back(std::move(o));
  }
  in.get(h.kind);
  in.get(h.time);
  std::string state;
  in.get(state);
  if (!in.at_end()) in.damaged("bytes after the state");
  return {std::move(h), CheckpointReader(std::move(state), path)};
}

}  // namespace iw
