// LCM's wire format by hand (bus/wire.h), held to LCM's own code: what the writer makes is
// byte for byte what LCM encodes, and what the readers accept (a split graph's part_frame_t,
// an image_t) is what bus::decode_message accepts, with the same fields, on valid messages
// and on a few thousand damaged ones.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/core.hpp>

#include "bus/bus.h"
#include "bus/wire.h"
#include "graspflow_msgs/tick_t.hpp"
#include "split/link.h"
#include "stages/lcm_codec.h"

namespace graspflow {
namespace {

template <class Msg>
std::vector<uint8_t> lcm_encoded(const Msg& m) {
  std::vector<uint8_t> out;
  bus::wire::append(m, out);
  return out;
}

vision::Image small_image() {
  vision::Image image;
  image.bgr.create(4, 6, CV_8UC3);
  cv::randu(image.bgr, 0, 255);
  return image;
}

/// A frame of the link as LCM's generated code writes it: an image and a tick, one port empty.
graspflow_msgs::part_frame_t frame_message() {
  graspflow_msgs::part_frame_t m;
  m.header = vision::make_header(9, "graspflow/g/a/to:b");
  m.header.provenance.origin = "graspflow/g";
  m.header.provenance.stages.push_back({"graspflow/g/a", "capture", 10, 20});
  m.header.provenance.num_stages = 1;
  m.graph = "g";
  m.from_part = "a";
  m.to_part = "b";
  m.session = 12345;
  m.sent = 3;
  m.end = false;
  m.probe = false;
  const std::pair<std::string, std::vector<uint8_t>> ports[] = {
      {"capture.left", lcm_encoded(vision::to_message(small_image(), vision::make_header(9, "s"), "bgr8"))},
      {"capture.right", {}},
      {"ticks.out", lcm_encoded([] {
         graspflow_msgs::tick_t t;
         t.header = vision::make_header(9, "s");
         t.value = 41;
         return t;
       }())}};
  for (const auto& [name, data] : ports) {
    graspflow_msgs::port_packet_t p;
    p.port = name;
    p.lcm_type = data.empty() ? "" : name == "ticks.out" ? "graspflow_msgs.tick_t" : "graspflow_msgs.image_t";
    p.data = data;
    p.size = static_cast<int32_t>(data.size());
    m.ports.push_back(p);
  }
  m.num_ports = static_cast<int32_t>(m.ports.size());
  return m;
}

TEST(Wire, WrittenInPlaceIsWhatLcmEncodes) {
  const graspflow_msgs::part_frame_t whole = frame_message();
  // As part.send writes a frame: the message without ports, its count set, then per port its
  // packet with size 0 and the payload's bytes after it.
  graspflow_msgs::part_frame_t shell = whole;
  shell.ports.clear();
  shell.num_ports = 0;
  std::vector<uint8_t> out;
  bus::wire::append(shell, out);
  bus::wire::set_last_int32(out, whole.num_ports);
  for (const auto& p : whole.ports) {
    graspflow_msgs::port_packet_t empty = p;
    empty.data.clear();
    empty.size = 0;
    bus::wire::append(empty, out, false);
    bus::wire::set_blob(out, p.data.data(), p.data.size());
  }
  EXPECT_EQ(out, lcm_encoded(whole));

  // An image's codec writes its rows straight from the image: the same bytes again.
  const vision::Image image = small_image();
  const auto header = vision::make_header(9, "s");
  const vision::PortCodec* codec = vision::find_port_codec(typeid(vision::Image));
  std::vector<uint8_t> image_bytes = {1, 2, 3};  // appended to what is there
  codec->encode(Packet::make(image, 9, Clock::now()), header, "bgr8", image_bytes);
  std::vector<uint8_t> expected = {1, 2, 3};
  bus::wire::append(vision::to_message(image, header, "bgr8"), expected);
  EXPECT_EQ(image_bytes, expected);
}

TEST(Wire, APartFrameReadInPlaceHasTheFieldsLcmDecodes) {
  const graspflow_msgs::part_frame_t m = frame_message();
  const std::vector<uint8_t> bytes = lcm_encoded(m);
  split::PartReceive::Arrived arrived;
  ASSERT_TRUE(split::PartReceive::read(bytes.data(), bytes.size(), arrived).is_ok());
  EXPECT_EQ(arrived.m.header.seq, 9);
  EXPECT_EQ(arrived.m.header.provenance.stages.at(0).stage, "capture");
  EXPECT_EQ(arrived.m.graph + arrived.m.from_part + arrived.m.to_part, "gab");
  EXPECT_EQ(arrived.m.session, 12345);
  EXPECT_EQ(arrived.m.sent, 3);
  ASSERT_EQ(arrived.m.ports.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(arrived.m.ports[k].port, m.ports[k].port);
    EXPECT_EQ(arrived.m.ports[k].lcm_type, m.ports[k].lcm_type);
    const auto [offset, size] = arrived.data[k];
    ASSERT_EQ(size, m.ports[k].data.size());
    EXPECT_TRUE(std::equal(m.ports[k].data.begin(), m.ports[k].data.end(), bytes.begin() + offset)) << k;
  }
  // The image inside, read in place, is the image.
  const vision::PortCodec* codec = vision::find_port_codec(typeid(vision::Image));
  const auto [offset, size] = arrived.data[0];
  auto image = codec->decode(bytes.data() + offset, size, 9, Clock::now());
  ASSERT_TRUE(image) << image.message();
  auto lcm_image = vision::from_message([&] {
    graspflow_msgs::image_t i;
    i.decode(m.ports[0].data.data(), 0, static_cast<int>(m.ports[0].data.size()));
    return i;
  }());
  EXPECT_EQ(cv::norm(image->get<vision::Image>().bgr, lcm_image->bgr, cv::NORM_INF), 0);
}

// The field limits of docs/lcm.md hold for a frame read in place as for any message.
TEST(Wire, APartFramePastItsLimitsIsRefusedAsOversized) {
  const auto refusal = [](const graspflow_msgs::part_frame_t& m) {
    const std::vector<uint8_t> bytes = lcm_encoded(m);
    split::PartReceive::Arrived arrived;
    const Status s = split::PartReceive::read(bytes.data(), bytes.size(), arrived);
    return s.is_ok() ? std::string("taken") : s.reason() + ": " + s.message();
  };
  graspflow_msgs::part_frame_t m = frame_message();
  EXPECT_EQ(refusal(m), "taken");
  m.ports.resize(bus::kMaxPartPorts + 1, m.ports[1]);  // empty ports
  m.num_ports = static_cast<int32_t>(m.ports.size());
  EXPECT_EQ(refusal(m), "oversized: ports: 65 entries, above 64");
  m = frame_message();
  m.graph = std::string(bus::kMaxNameBytes + 1, 'g');
  EXPECT_EQ(refusal(m).rfind("oversized: graph: ", 0), 0u) << refusal(m);
  m = frame_message();
  m.ports[1].data.assign(bus::kMaxImageBytes + 1, 0);
  m.ports[1].size = static_cast<int32_t>(m.ports[1].data.size());
  EXPECT_EQ(refusal(m), "oversized: ports[].data: 67108865 entries, above 67108864");
}

/// Damaged copies of `good`: bytes changed, cut short, lengthened.
std::vector<std::vector<uint8_t>> damaged(const std::vector<uint8_t>& good, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::vector<uint8_t>> out;
  for (int i = 0; i < n; ++i) {
    std::vector<uint8_t> b = good;
    switch (i % 4) {
      case 0:
      case 1:  // one to three bytes changed, near the front more often: the fields are there
        for (int k = 0, changes = 1 + static_cast<int>(rng() % 3); k < changes; ++k) {
          const size_t at = rng() % 2 ? rng() % std::min<size_t>(b.size(), 200) : rng() % b.size();
          b[at] = static_cast<uint8_t>(rng() % 4 == 0 ? b[at] ^ 1 : rng());
        }
        break;
      case 2:
        b.resize(rng() % b.size());
        break;
      case 3:
        b.push_back(static_cast<uint8_t>(rng()));
        break;
    }
    out.push_back(std::move(b));
  }
  return out;
}

TEST(Wire, DamagedPartFramesAreRefusedExactlyWhereDecodeMessageRefusesThem) {
  const std::vector<uint8_t> good = lcm_encoded(frame_message());
  int both_took = 0, both_refused = 0;
  for (const auto& b : damaged(good, 4000, 7)) {
    graspflow_msgs::part_frame_t lcm;
    const Status by_lcm = bus::decode_message(b.data(), static_cast<int>(b.size()), lcm);
    split::PartReceive::Arrived arrived;
    const Status by_hand = split::PartReceive::read(b.data(), b.size(), arrived);
    if (by_hand.is_ok()) {
      ASSERT_TRUE(by_lcm.is_ok()) << "taken by hand, refused by LCM: " << by_lcm.message();
      ++both_took;
      EXPECT_EQ(arrived.m.header.seq, lcm.header.seq);
      EXPECT_EQ(arrived.m.header.sender, lcm.header.sender);
      EXPECT_EQ(arrived.m.graph, lcm.graph);
      EXPECT_EQ(arrived.m.session, lcm.session);
      EXPECT_EQ(arrived.m.sent, lcm.sent);
      ASSERT_EQ(arrived.m.ports.size(), lcm.ports.size());
      for (size_t k = 0; k < lcm.ports.size(); ++k) {
        EXPECT_EQ(arrived.m.ports[k].port, lcm.ports[k].port);
        ASSERT_EQ(arrived.data[k].second, lcm.ports[k].data.size());
        EXPECT_TRUE(std::equal(lcm.ports[k].data.begin(), lcm.ports[k].data.end(), b.begin() + arrived.data[k].first));
      }
    } else if (by_lcm.is_ok()) {
      // LCM's generated code keeps whatever byte a boolean has; the reader takes 0 and 1 only.
      EXPECT_NE(by_hand.message().find("a boolean of"), std::string::npos) << by_hand.message();
    } else {
      ++both_refused;
    }
  }
  // Both kinds met often enough to mean something.
  EXPECT_GT(both_took, 400);
  EXPECT_GT(both_refused, 1500);
}

TEST(Wire, DamagedImagesAreRefusedExactlyWhereDecodeMessageRefusesThem) {
  const vision::PortCodec* codec = vision::find_port_codec(typeid(vision::Image));
  const std::vector<uint8_t> good = lcm_encoded(vision::to_message(small_image(), vision::make_header(9, "s"), "bgr8"));
  int both_took = 0, both_refused = 0;
  for (const auto& b : damaged(good, 4000, 11)) {
    graspflow_msgs::image_t lcm;
    Status by_lcm = bus::decode_message(b.data(), static_cast<int>(b.size()), lcm);
    Result<vision::Image> lcm_image = Status::error("not decoded");
    if (by_lcm.is_ok()) lcm_image = vision::from_message(lcm);
    const auto by_hand = codec->decode(b.data(), b.size(), 9, Clock::now());
    ASSERT_EQ(by_hand.is_ok(), by_lcm.is_ok() && lcm_image.is_ok())
        << (by_hand ? "taken by hand" : by_hand.message()) << " / LCM: " << by_lcm.message();
    if (by_hand) {
      ++both_took;
      EXPECT_EQ(cv::norm(by_hand->get<vision::Image>().bgr, lcm_image->bgr, cv::NORM_INF), 0);
    } else {
      ++both_refused;
    }
  }
  EXPECT_GT(both_took, 400);
  EXPECT_GT(both_refused, 1500);
}

}  // namespace
}  // namespace graspflow
