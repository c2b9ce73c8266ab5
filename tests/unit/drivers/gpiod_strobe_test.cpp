// SPDX-License-Identifier: MIT
// GpiodStrobe against recorded GPIO lines and a fake clock: line requests, edge
// order and timing, pulse limits, and lines left low on failure and exit.
#include "drivers/gpiod/gpiod_strobe.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "tests/unit/drivers/fake_v4l2.hpp"

namespace fabmark::drivers::gpiod {
namespace {

using ::testing::_;
using ::testing::AllOf;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::Invoke;
using ::testing::NiceMock;
using ::testing::Return;
using ::testing::StrEq;

struct Edge {
  int line;
  int value;
  MonoNs at;
};

class MockLines : public GpioLines {
 public:
  MOCK_METHOD(Result<int>, request_output, (const LineSpec& spec, const char* consumer), (override));
  MOCK_METHOD(Status, set_value, (int handle, int value), (override));
  MOCK_METHOD(void, release, (int handle), (override));
};

class GpiodStrobeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ON_CALL(lines, set_value(_, _)).WillByDefault(Invoke([this](int h, int v) {
      edges.push_back({h, v, clock.now_ns()});
      return Status::ok();
    }));
  }
  GpiodStrobeConfig config() {
    GpiodStrobeConfig c;
    c.strobe = {"gpiochip0", "ir-strobe", -1, true};
    c.consumer = "fabmark-test";
    return c;
  }
  test::FakeV4l2 clock;  // only its clock is used
  NiceMock<MockLines> lines;
  std::vector<Edge> edges;
};

TEST_F(GpiodStrobeTest, RequestsLinesByNameWithConsumerAndActiveLow) {
  GpiodStrobeConfig c = config();
  c.trigger = LineSpec{"gpiochip1", "", 7, false};
  EXPECT_CALL(lines, request_output(AllOf(Field(&LineSpec::name, "ir-strobe"), Field(&LineSpec::active_low, true)),
                                    StrEq("fabmark-test")))
      .WillOnce(Return(Result<int>(0)));
  EXPECT_CALL(lines, request_output(AllOf(Field(&LineSpec::chip, "gpiochip1"), Field(&LineSpec::offset, 7)), _))
      .WillOnce(Return(Result<int>(1)));
  auto s = GpiodStrobe::open(clock, lines, c);
  ASSERT_TRUE(s);
  EXPECT_TRUE((*s)->has_trigger());
  EXPECT_CALL(lines, release(0));
  EXPECT_CALL(lines, release(1));
}

TEST_F(GpiodStrobeTest, RequestFailureIsReturned) {
  EXPECT_CALL(lines, request_output(_, _))
      .WillOnce(Return(Result<int>(sys_error("gpiochip0", "gpiod_line_request", EBUSY))));
  auto s = GpiodStrobe::open(clock, lines, config());
  ASSERT_FALSE(s);
  EXPECT_STREQ(s.status().c_str(), "gpiochip0: gpiod_line_request: Device or resource busy");
}

TEST_F(GpiodStrobeTest, FireMakesOnePulseOfTheGivenWidthAfterTheDelay) {
  ON_CALL(lines, request_output(_, _)).WillByDefault(Return(Result<int>(0)));
  auto s = GpiodStrobe::open(clock, lines, config());
  ASSERT_TRUE(s);
  const MonoNs t0 = clock.now_ns();
  ASSERT_TRUE((*s)->fire({ms_to_ns(2), ms_to_ns(1)}));
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].value, 1);
  EXPECT_EQ(edges[0].at, t0 + ms_to_ns(1));
  EXPECT_EQ(edges[1].value, 0);
  EXPECT_EQ(edges[1].at - edges[0].at, ms_to_ns(2));
  EXPECT_EQ((*s)->last_pulse_ns(), t0 + ms_to_ns(1));
}

TEST_F(GpiodStrobeTest, ArmTriggersTheExposureThenLightsIt) {
  GpiodStrobeConfig c = config();
  c.trigger = LineSpec{"gpiochip0", "cam-trigger", -1, false};
  c.trigger_width_ns = 100'000;
  EXPECT_CALL(lines, request_output(_, _)).WillOnce(Return(Result<int>(0))).WillOnce(Return(Result<int>(1)));
  auto s = GpiodStrobe::open(clock, lines, c);
  ASSERT_TRUE(s);
  const MonoNs t0 = clock.now_ns();
  ASSERT_TRUE((*s)->arm({ms_to_ns(3), ms_to_ns(0.5)}));
  ASSERT_EQ(edges.size(), 4u);
  // trigger up, trigger down (100 us), strobe up (500 us), strobe down (3.5 ms)
  EXPECT_EQ(edges[0].line, 1);
  EXPECT_EQ(edges[0].value, 1);
  EXPECT_EQ(edges[0].at, t0);
  EXPECT_EQ(edges[1].line, 1);
  EXPECT_EQ(edges[1].value, 0);
  EXPECT_EQ(edges[2].line, 0);
  EXPECT_EQ(edges[2].at, t0 + ms_to_ns(0.5));
  EXPECT_EQ(edges[3].at, t0 + ms_to_ns(3.5));
  EXPECT_EQ((*s)->last_pulse_ns() - (*s)->last_trigger_ns(), ms_to_ns(0.5));
}

TEST_F(GpiodStrobeTest, OverlongPulseIsRejectedBeforeAnyEdge) {
  ON_CALL(lines, request_output(_, _)).WillByDefault(Return(Result<int>(0)));
  auto s = GpiodStrobe::open(clock, lines, config());
  ASSERT_TRUE(s);
  Status r = (*s)->fire({ms_to_ns(50), 0});
  EXPECT_EQ(r.code(), ErrorCode::out_of_range);
  EXPECT_THAT(r.c_str(), HasSubstr("gpiochip0"));
  EXPECT_TRUE(edges.empty());
}

TEST_F(GpiodStrobeTest, FailedEdgeLeavesTheLineLow) {
  ON_CALL(lines, request_output(_, _)).WillByDefault(Return(Result<int>(0)));
  auto s = GpiodStrobe::open(clock, lines, config());
  ASSERT_TRUE(s);
  EXPECT_CALL(lines, set_value(0, 1)).WillOnce(Return(Status::ok()));
  EXPECT_CALL(lines, set_value(0, 0))
      .WillOnce(Return(sys_error("gpiochip0", "gpiod_line_set_value", EIO)))
      .WillOnce(Return(Status::ok()))   // the recovery write
      .WillOnce(Return(Status::ok()));  // the destructor's
  Status r = (*s)->fire({ms_to_ns(1), 0});
  EXPECT_EQ(r.code(), ErrorCode::io_error);
  EXPECT_THAT(r.c_str(), HasSubstr("gpiod_line_set_value"));
}

}  // namespace
}  // namespace fabmark::drivers::gpiod
