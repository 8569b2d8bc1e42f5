// The checkpoint byte streams (state_stream.h).
#include "core/state_stream.h"

#include <string>

namespace iw {

void CheckpointReader::need(std::size_t n) const {
  if (n > bytes_.size() - pos_)
    damaged("it ends " + std::to_string(n - (bytes_.size() - pos_)) + " bytes early");
}

std::uint64_t CheckpointReader::count(std::size_t element) {
  const auto n = get<std::uint64_t>();
  if (element > 0 && n > (bytes_.size() - pos_) / element)
    damaged("a length of " + std::to_string(n) + " runs past its end");
  return n;
}

void CheckpointReader::tag(const char* name) {
  std::string got;
  get(got);
  if (got != name)
    damaged(std::string("section '") + name + "' expected, found '" + got.substr(0, 40) + "'");
}

void CheckpointReader::damaged(const std::string& what) const {
  throw InputError(source_ + ": the checkpoint is damaged (" + what +
                   "); run the scene again without --resume");
}

}  // namespace iw
