// Fuzzes the topic list of ?topics= and of the "subscribe" control message: any text is either
// refused with a reason (an unknown name is quoted in it) or gives a non-empty set of known
// topics; the set written back as text parses to the same set, and writing it again is stable.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ws/encode.hpp"

using namespace marionette::ws;

namespace {
void require(bool condition) {
  if (!condition) std::abort();
}
constexpr unsigned all_topics = topic_bit(topic::pose) | topic_bit(topic::gesture) |
                                topic_bit(topic::motion) | topic_bit(topic::imu) | topic_bit(topic::sensor);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  unsigned topics = 0;
  std::string error;
  if (!parse_topics(text, topics, error)) {
    require(!error.empty());
    require(error == "no topic given" || error.rfind("unknown topic \"", 0) == 0);
    return 0;
  }
  require(error.empty());
  require(topics != 0 && (topics & ~all_topics) == 0);
  const std::string written = topics_to_string(topics);
  unsigned again = 0;
  require(parse_topics(written, again, error));
  require(again == topics);
  require(topics_to_string(again) == written);
  return 0;
}
