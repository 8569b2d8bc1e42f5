// libFuzzer target for the scene loader: the input bytes are the text of a scene file, given to
// iw::load_scene_text. A comment line of the form "#set key.path=value" also becomes a --set
// override (the line stays a TOML comment, so any scene file is a valid seed and the override
// parser gets fuzzed too).
//
// Expected outcome for bad input: iw::InputError whose message is one line that starts with the
// scene's name (or with "--set " for an override). Anything else is a finding: a crash, a
// sanitizer report, a hang, another exception type (it escapes and aborts), or a malformed
// message (abort() below, so libFuzzer saves the input).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/io/scene_loader.h"

namespace {

constexpr std::string_view kName = "fuzz.toml";
constexpr std::string_view kSetPrefix = "#set ";
constexpr std::size_t kMaxOverrides = 8;

std::vector<std::string> overrides_in(std::string_view text) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin < text.size() && out.size() < kMaxOverrides) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    if (line.substr(0, kSetPrefix.size()) == kSetPrefix) {
      out.emplace_back(line.substr(kSetPrefix.size()));
    }
    begin = end + 1;
  }
  return out;
}

// IW_FUZZ_VERBOSE=1 prints each outcome (for looking at single inputs, not for fuzzing).
bool verbose() {
  static const bool on = std::getenv("IW_FUZZ_VERBOSE") != nullptr;
  return on;
}

[[noreturn]] void finding(const char* what, const std::string& message) {
  std::fprintf(stderr, "fuzz_scene_loader: %s: %s\n", what, message.c_str());
  std::abort();
}

void check_message(const std::string& message) {
  if (message.empty()) finding("empty InputError message", message);
  for (const char ch : message) {
    if (ch == '\n' || ch == '\r') finding("InputError message spans several lines", message);
  }
  const bool located = message.rfind(std::string(kName) + ":", 0) == 0;
  const bool from_set = message.rfind("--set ", 0) == 0;
  if (!located && !from_set) finding("InputError message does not name the scene", message);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // base_dir: a folder without meshes, so a [bodies.geometry] file is looked up and not found
    // unless the scene names an absolute path.
    (void)iw::load_scene_text(text, std::string(kName), overrides_in(text), "/nonexistent");
    if (verbose()) std::fprintf(stderr, "loaded\n");
  } catch (const iw::InputError& e) {
    if (verbose()) std::fprintf(stderr, "InputError: %s\n", e.what());
    check_message(e.what());
  }
  return 0;
}
