// firmware/core: FixedVector, RingBuffer, Result<T>, LineWriter.
#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <limits>
#include <string>

#include "firmware/core/fixed_vector.hpp"
#include "firmware/core/line_writer.hpp"
#include "firmware/core/result.hpp"

namespace {

using swarmsat::FixedVector;
using swarmsat::LineWriter;
using swarmsat::Result;
using swarmsat::RingBuffer;
using swarmsat::Status;

// ---------------------------------------------------------------- FixedVector

TEST(FixedVector, StartsEmpty) {
  FixedVector<int, 3> v;
  EXPECT_TRUE(v.empty());
  EXPECT_FALSE(v.full());
  EXPECT_EQ(v.size(), 0u);
  EXPECT_EQ(v.begin(), v.end());
  static_assert(FixedVector<int, 3>::capacity() == 3);
}

TEST(FixedVector, PushUntilFullThenPushFailsAndChangesNothing) {
  FixedVector<int, 3> v;
  EXPECT_TRUE(v.push_back(10));
  EXPECT_TRUE(v.push_back(20));
  EXPECT_FALSE(v.full());
  EXPECT_TRUE(v.push_back(30));
  EXPECT_TRUE(v.full());
  EXPECT_FALSE(v.push_back(40));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], 10);
  EXPECT_EQ(v[1], 20);
  EXPECT_EQ(v[2], 30);
  int sum = 0;
  for (int x : v) sum += x;
  EXPECT_EQ(sum, 60);
}

TEST(FixedVector, PopBackAndClear) {
  FixedVector<int, 4> v;
  v.pop_back();  // on empty: a no-op
  EXPECT_EQ(v.size(), 0u);
  ASSERT_TRUE(v.push_back(1));
  ASSERT_TRUE(v.push_back(2));
  v.pop_back();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], 1);
  ASSERT_TRUE(v.push_back(3));
  EXPECT_EQ(v[1], 3);
  v.clear();
  EXPECT_TRUE(v.empty());
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(v.push_back(i));
  EXPECT_FALSE(v.push_back(99));
}

// ----------------------------------------------------------------- RingBuffer

TEST(RingBuffer, EmptyPopFails) {
  RingBuffer<int, 2> r;
  int out = -1;
  EXPECT_TRUE(r.empty());
  EXPECT_FALSE(r.pop(out));
  EXPECT_EQ(out, -1);
}

TEST(RingBuffer, FifoOrder) {
  RingBuffer<int, 4> r;
  for (int i = 1; i <= 3; ++i) ASSERT_TRUE(r.push(i));
  EXPECT_EQ(r.front(), 1);
  int out = 0;
  for (int i = 1; i <= 3; ++i) {
    ASSERT_TRUE(r.pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_TRUE(r.empty());
}

TEST(RingBuffer, PushOnFullFailsAndNeverOverwritesTheOldest) {
  RingBuffer<int, 3> r;
  ASSERT_TRUE(r.push(1));
  ASSERT_TRUE(r.push(2));
  ASSERT_TRUE(r.push(3));
  EXPECT_TRUE(r.full());
  EXPECT_FALSE(r.push(4));
  EXPECT_EQ(r.size(), 3u);
  int out = 0;
  ASSERT_TRUE(r.pop(out));
  EXPECT_EQ(out, 1);
  EXPECT_FALSE(r.full());
  EXPECT_TRUE(r.push(5));
  for (int want : {2, 3, 5}) {
    ASSERT_TRUE(r.pop(out));
    EXPECT_EQ(out, want);
  }
}

TEST(RingBuffer, WrapAround) {
  RingBuffer<int, 4> r;
  int out = 0;
  int next_in = 0, next_out = 0;
  // Three in, two out, repeatedly: head and tail wrap many times.
  for (int round = 0; round < 50; ++round) {
    for (int i = 0; i < 3 && !r.full(); ++i) ASSERT_TRUE(r.push(next_in++));
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(r.pop(out));
      EXPECT_EQ(out, next_out++);
    }
  }
  while (r.pop(out)) {
    EXPECT_EQ(out, next_out++);
  }
  EXPECT_EQ(next_out, next_in);
}

TEST(RingBuffer, MatchesADequeModel) {
  RingBuffer<uint16_t, 7> r;
  std::deque<uint16_t> model;
  uint32_t seed = 12345;
  for (int i = 0; i < 5000; ++i) {
    seed = seed * 1103515245u + 12345u;
    const uint16_t v = static_cast<uint16_t>(seed >> 16);
    if ((seed >> 8) % 3 != 0) {
      const bool pushed = r.push(v);
      EXPECT_EQ(pushed, model.size() < 7);
      if (pushed) model.push_back(v);
    } else {
      uint16_t out = 0;
      const bool popped = r.pop(out);
      ASSERT_EQ(popped, !model.empty());
      if (popped) {
        EXPECT_EQ(out, model.front());
        model.pop_front();
      }
    }
    ASSERT_EQ(r.size(), model.size());
    if (!model.empty()) {
      ASSERT_EQ(r.front(), model.front());
    }
  }
}

TEST(RingBuffer, ClearEmpties) {
  RingBuffer<int, 2> r;
  ASSERT_TRUE(r.push(1));
  ASSERT_TRUE(r.push(2));
  r.clear();
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(r.push(3));
  int out = 0;
  ASSERT_TRUE(r.pop(out));
  EXPECT_EQ(out, 3);
}

// --------------------------------------------------------------------- Result

TEST(Result, HoldsAValue) {
  Result<int> r = 42;
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(static_cast<bool>(r));
  EXPECT_EQ(r.status(), Status::ok);
  EXPECT_EQ(r.value(), 42);
  EXPECT_EQ(r.value_or(7), 42);
  r.value() = 43;
  EXPECT_EQ(r.value(), 43);
}

TEST(Result, HoldsAnError) {
  Result<int> r = Status::timeout;
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(static_cast<bool>(r));
  EXPECT_EQ(r.status(), Status::timeout);
  EXPECT_EQ(r.value_or(7), 7);
}

TEST(Result, AnOkStatusWithoutAValueIsNotOk) {
  Result<int> r = Status::ok;
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status(), Status::invalid_argument);
}

struct Counted {
  static inline int live = 0;
  static inline int copies = 0;
  int v;
  explicit Counted(int x) : v(x) { ++live; }
  Counted(const Counted& o) : v(o.v) {
    ++live;
    ++copies;
  }
  Counted& operator=(const Counted& o) = default;
  ~Counted() { --live; }
};

TEST(Result, ConstructsAndDestroysItsValueExactlyOnce) {
  Counted::live = 0;
  {
    Result<Counted> a = Counted(1);
    EXPECT_EQ(Counted::live, 1);
    Result<Counted> b = a;  // copy holds its own value
    EXPECT_EQ(Counted::live, 2);
    EXPECT_EQ(b.value().v, 1);
    Result<Counted> e = Status::no_device;
    EXPECT_EQ(Counted::live, 2);
    b = e;  // value destroyed, error copied
    EXPECT_EQ(Counted::live, 1);
    EXPECT_FALSE(b.ok());
    EXPECT_EQ(b.status(), Status::no_device);
    e = a;  // error replaced by a value
    EXPECT_EQ(Counted::live, 2);
    ASSERT_TRUE(e.ok());
    EXPECT_EQ(e.value().v, 1);
    a = a;  // self-assignment keeps the value
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a.value().v, 1);
    EXPECT_EQ(Counted::live, 2);
  }
  EXPECT_EQ(Counted::live, 0);
}

// ----------------------------------------------------------------- LineWriter

template <size_t N>
std::string text(const LineWriter<N>& w) {
  return std::string(reinterpret_cast<const char*>(w.data()), w.size());
}

TEST(LineWriter, StringsCharsAndKeyValues) {
  LineWriter<64> w;
  w.str("HB").kv("node", "sat-1").kv("n", 12).ch('!').str(nullptr);
  EXPECT_EQ(text(w), "HB node=sat-1 n=12!");
  EXPECT_FALSE(w.truncated());
}

TEST(LineWriter, UnsignedNumbers) {
  LineWriter<64> w;
  w.u64(0).ch(' ').u64(7).ch(' ').u64(1000).ch(' ').u64(std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(text(w), "0 7 1000 18446744073709551615");
}

TEST(LineWriter, SignedNumbers) {
  LineWriter<80> w;
  w.i64(0).ch(' ').i64(-1).ch(' ').i64(-1234).ch(' ').i64(56);
  w.ch(' ').i64(std::numeric_limits<int64_t>::max());
  w.ch(' ').i64(std::numeric_limits<int64_t>::min());
  EXPECT_EQ(text(w), "0 -1 -1234 56 9223372036854775807 -9223372036854775808");
}

struct FixedCase {
  int64_t value;
  int decimals;
  const char* want;
};

TEST(LineWriter, FixedDecimals) {
  const FixedCase cases[] = {
      {7605, 3, "7.605"},   {-5, 2, "-0.05"},     {-7605, 3, "-7.605"}, {0, 3, "0.000"},
      {1, 3, "0.001"},      {1000, 3, "1.000"},   {123456, 2, "1234.56"}, {5, 0, "5"},
      {-5, 0, "-5"},        {99, 1, "9.9"},       {-100, 2, "-1.00"},   {3873, 3, "3.873"},
  };
  for (const FixedCase& c : cases) {
    LineWriter<40> w;
    w.fixed(c.value, c.decimals);
    EXPECT_EQ(text(w), c.want) << "fixed(" << c.value << ", " << c.decimals << ")";
  }
}

// i64() takes care of INT64_MIN (it cannot be negated); fixed() must as well.
TEST(LineWriter, FixedHandlesTheMostNegativeValue) {
  LineWriter<40> w;
  w.fixed(std::numeric_limits<int64_t>::min(), 3);
  EXPECT_EQ(text(w), "-9223372036854775.808");
}

TEST(LineWriter, TruncatesAndRemembers) {
  LineWriter<8> w;
  w.str("1234567");
  EXPECT_FALSE(w.truncated());
  w.ch('8');  // exactly full is not truncated
  EXPECT_FALSE(w.truncated());
  EXPECT_EQ(text(w), "12345678");
  w.ch('9');
  EXPECT_TRUE(w.truncated());
  EXPECT_EQ(w.size(), 8u);
  EXPECT_EQ(text(w), "12345678");
  w.u64(123);  // still nothing more
  EXPECT_EQ(text(w), "12345678");
  w.clear();
  EXPECT_FALSE(w.truncated());
  EXPECT_EQ(w.size(), 0u);
  w.fixed(-1234, 2);
  EXPECT_EQ(text(w), "-12.34");
}

TEST(LineWriter, TruncationInsideANumberKeepsItsLeadingDigits) {
  LineWriter<4> w;
  w.u64(123456);
  EXPECT_TRUE(w.truncated());
  EXPECT_EQ(text(w), "1234");
}

}  // namespace
