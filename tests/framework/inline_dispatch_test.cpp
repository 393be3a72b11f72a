// SubscribeOptions::inline_dispatch over real Fast DDS in one process: callbacks run on the delivering
// thread, yet a component's callbacks never overlap, lifecycle still gates them, and chains of inline
// components (which Fast DDS delivers synchronously inside each other's writes) never deadlock.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "dds_test.hpp"
#include "snnpilot/framework/component.hpp"
#include "snnpilot/msg/AttitudeSetpoint.h"
#include "test_components.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace std::chrono_literals;
using snnpilot::test::eventually;
using snnpilot::test::Sender;
using Msg = msg::AttitudeSetpoint;

namespace {

/// Command QoS, the callback run on the delivering thread.
SubscribeOptions inline_command() {
  SubscribeOptions o;
  o.qos = QosProfile::Command;
  o.inline_dispatch = true;
  return o;
}

void spin_for(std::chrono::microseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < end) {
  }
}

/// Records overlap between its callbacks: inline `fast`, queued `slow`, and a 1 ms timer.
class OverlapProbe : public Component {
 public:
  std::atomic<int> overlaps{0}, fast_count{0}, slow_count{0}, timer_count{0};
  std::atomic<int> fast_off_executor{0};  // inline callbacks that ran on another thread than the timer's

 protected:
  void on_configure() override {
    const SubscribeOptions o = inline_command();
    create_subscription<Msg>(
        "fast", [this](const Msg&) { body(fast_count, true); }, o);
    create_subscription<Msg>("slow", QosProfile::Command, [this](const Msg&) { body(slow_count, false); });
    create_timer(1ms, [this] {
      executor_thread_ = std::this_thread::get_id();
      body(timer_count, false);
    });
  }

 private:
  void body(std::atomic<int>& counter, bool is_inline) {
    if (busy_.exchange(true)) overlaps.fetch_add(1);
    if (is_inline && std::this_thread::get_id() != executor_thread_) fast_off_executor.fetch_add(1);
    spin_for(20us);  // long enough that an overlap, if possible, happens
    counter.fetch_add(1);
    busy_.store(false);
  }
  std::atomic<bool> busy_{false};
  std::thread::id executor_thread_;
};

/// Inline subscriber whose callback can be made slow (for the deactivate barrier).
class InlineCounter : public Component {
 public:
  std::atomic<int> count{0};
  std::atomic<bool> started{false}, finished{false};
  std::chrono::milliseconds hold{0};

 protected:
  void on_configure() override {
    const SubscribeOptions o = inline_command();
    create_subscription<Msg>(
        "topic",
        [this](const Msg&) {
          started = true;
          std::this_thread::sleep_for(hold);  // only this test blocks in an inline callback
          count.fetch_add(1);
          finished = true;
        },
        o);
  }
};

// Set by the chain's first component around its publish: the second one sees it when Fast DDS delivers
// synchronously inside the first one's write (the nesting inline dispatch must survive).
thread_local bool t_inside_ping = false;

/// One link of a ping-pong chain: on `in` seq k, publishes seq k+1 on `out` until `last`; a 1 ms timer
/// also publishes on `out` (seq marker kNoise, ignored) so executor callbacks contend with inline ones.
class ChainLink : public Component {
 public:
  static constexpr std::uint64_t kNoise = ~0ull;
  ChainLink(std::string in, std::string out, std::uint64_t last, bool is_ping)
      : in_(std::move(in)), out_(std::move(out)), last_(last), is_ping_(is_ping) {}
  std::atomic<int> handled{0}, nested{0}, overlaps{0};
  Publisher<Msg> pub;

 protected:
  void on_configure() override {
    pub = create_publisher<Msg>(out_, QosProfile::Command);
    const SubscribeOptions o = inline_command();
    create_subscription<Msg>(
        in_, [this](const Msg& m) { on_msg(m); }, o);
    create_timer(1ms, [this] {
      Msg n;
      n.seq(kNoise);
      pub.publish(n);
    });
  }

 private:
  void on_msg(const Msg& m) {
    if (busy_.exchange(true)) overlaps.fetch_add(1);
    if (!is_ping_ && t_inside_ping) nested.fetch_add(1);
    if (m.seq() == kNoise) {
      busy_.store(false);
      return;
    }
    handled.fetch_add(1);
    busy_.store(false);  // the publish below may re-enter the chain through the other link
    if (m.seq() >= last_) return;
    Msg n = m;
    n.seq(m.seq() + 1);
    if (is_ping_) t_inside_ping = true;
    pub.publish(n);
    if (is_ping_) t_inside_ping = false;
  }
  std::string in_, out_;
  std::uint64_t last_;
  bool is_ping_;
  std::atomic<bool> busy_{false};
};

/// Publishes to its own inline subscription from inside the callback until `last`.
class SelfLoop : public Component {
 public:
  explicit SelfLoop(std::uint64_t last) : last_(last) {}
  std::atomic<int> handled{0}, max_depth{0};
  Publisher<Msg> pub;

 protected:
  void on_configure() override {
    pub = create_publisher<Msg>("loop", QosProfile::Command);
    const SubscribeOptions o = inline_command();
    create_subscription<Msg>(
        "loop",
        [this](const Msg& m) {
          const int d = ++depth_;
          max_depth = std::max(max_depth.load(), d);
          ++handled;
          if (m.seq() < last_) {
            Msg n;
            n.seq(m.seq() + 1);
            pub.publish(n);  // delivered to ourselves, maybe synchronously on this very thread
          }
          --depth_;
        },
        o);
  }

 private:
  std::uint64_t last_;
  int depth_ = 0;
};

class InlineDispatchTest : public test::DdsTest {
 protected:
  InlineDispatchTest() : DdsTest("inl") {}
};

}  // namespace

TEST_F(InlineDispatchTest, InlineCallbacksNeverOverlapExecutorCallbacksOrTimers) {
  // GIVEN a component with an inline subscription, a queued one and a 1 ms timer
  OverlapProbe probe;
  Sender<Msg> fast_a(QosProfile::Command, "fast"), fast_b(QosProfile::Command, "fast"),
      slow(QosProfile::Command, "slow");
  for (Component* c : std::initializer_list<Component*>{&fast_a, &fast_b, &slow})
    ASSERT_TRUE(c->configure(ctx("tx")).ok);
  ASSERT_TRUE(probe.configure(ctx("probe")).ok);
  for (Component* c : std::initializer_list<Component*>{&fast_a, &fast_b, &slow, &probe})
    ASSERT_TRUE(c->activate().ok);
  ASSERT_TRUE(fast_a.pub.wait_for_matched(1, 5s));
  ASSERT_TRUE(fast_b.pub.wait_for_matched(1, 5s));
  ASSERT_TRUE(slow.pub.wait_for_matched(1, 5s));
  // AND the probe's report of the second writer on `fast` (run on its own thread) done, then samples one at
  // a time until one has run inline (a sample that finds the component busy, here with its 1 ms timer, is
  // queued instead; and during the blast below the ones after a queued sample queue behind it, so the
  // blast alone might run none inline)
  ASSERT_TRUE(eventually([&] { return probe.error_count() >= 1; }));
  int paced = 0;
  while (paced < 100 && probe.inline_runs() == 0) {
    Msg m;
    m.seq(static_cast<std::uint64_t>(paced++));
    fast_a.send(m);
    ASSERT_TRUE(eventually([&] { return probe.fast_count == paced; }));
  }
  ASSERT_GT(probe.inline_runs(), 0u);
  // WHEN three threads publish at once (two on the inline topic, one on the queued one)
  constexpr int kEach = 1500;
  auto blast = [](Sender<Msg>& s) {
    for (int i = 0; i < kEach; ++i) {
      Msg m;
      m.seq(static_cast<std::uint64_t>(i));
      s.send(m);
      if (i % 50 == 0) std::this_thread::sleep_for(200us);  // let the timer in between
    }
  };
  std::thread t1(blast, std::ref(fast_a)), t2(blast, std::ref(fast_b)), t3(blast, std::ref(slow));
  t1.join();
  t2.join();
  t3.join();
  // THEN every sample is handled and none overlapped another callback or a timer
  ASSERT_TRUE(eventually([&] { return probe.fast_count == 2 * kEach + paced && probe.slow_count == kEach; }))
      << probe.fast_count << " " << probe.slow_count;
  EXPECT_EQ(probe.overlaps.load(), 0);
  EXPECT_GT(probe.timer_count.load(), 0);
  EXPECT_GT(probe.fast_off_executor.load(), 0);
  EXPECT_EQ(probe.inline_runs() + probe.inline_fallbacks(), static_cast<std::uint64_t>(2 * kEach + paced));
  probe.shutdown();
}

TEST_F(InlineDispatchTest, LifecycleGatesInlineCallbacksAndDeactivateWaitsForARunningOne) {
  // GIVEN an inline subscriber that is configured but not active
  InlineCounter rx;
  Sender<Msg> tx(QosProfile::Command);
  ASSERT_TRUE(up(tx, "tx"));
  ASSERT_TRUE(rx.configure(ctx("rx")).ok);
  ASSERT_TRUE(tx.pub.wait_for_matched(1, 5s));
  // WHEN samples arrive while INACTIVE, THEN it does not react
  for (int i = 0; i < 10; ++i) tx.send(Msg{});
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(rx.count.load(), 0);
  EXPECT_EQ(rx.received_count(), 10u);
  // WHEN active, THEN it does
  ASSERT_TRUE(rx.activate().ok);
  for (int i = 0; i < 10; ++i) tx.send(Msg{});
  ASSERT_TRUE(eventually([&] { return rx.count == 10; }));
  // WHEN deactivated while a (slow) inline callback is running, THEN deactivate returns only after it
  rx.hold = 150ms;
  rx.started = false;
  rx.finished = false;
  std::thread sender([&] { tx.send(Msg{}); });
  ASSERT_TRUE(eventually([&] { return rx.started.load(); }));
  ASSERT_TRUE(rx.deactivate().ok);
  EXPECT_TRUE(rx.finished.load());
  sender.join();
  // AND afterwards nothing reacts
  rx.hold = 0ms;
  const int before = rx.count.load();
  for (int i = 0; i < 10; ++i) tx.send(Msg{});
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(rx.count.load(), before);
  rx.shutdown();
  tx.shutdown();
}

TEST_F(InlineDispatchTest, ChainOfTwoInlineComponentsInOneProcessNeverDeadlocks) {
  // GIVEN ping (in `a`, out `b`) and pong (in `b`, out `a`), both inline, both with a 1 ms timer
  // publishing to the other — executor callbacks and inline callbacks of both take both locks
  constexpr std::uint64_t kLast = 400;
  ChainLink ping("a", "b", kLast, true), pong("b", "a", kLast, false);
  Sender<Msg> kick(QosProfile::Command, "a");
  ASSERT_TRUE(ping.configure(ctx("ping")).ok);
  ASSERT_TRUE(pong.configure(ctx("pong")).ok);
  ASSERT_TRUE(kick.configure(ctx("kick")).ok);
  for (Component* c : std::initializer_list<Component*>{&ping, &pong, &kick}) ASSERT_TRUE(c->activate().ok);
  ASSERT_TRUE(ping.pub.wait_for_matched(1, 5s));
  ASSERT_TRUE(pong.pub.wait_for_matched(1, 5s));
  ASSERT_TRUE(kick.pub.wait_for_matched(1, 5s));
  // WHEN four threads each start a chain of kLast hops at once
  constexpr int kChains = 4;
  std::vector<std::thread> starters;
  for (int c = 0; c < kChains; ++c)
    starters.emplace_back([&] {
      Msg m;
      m.seq(0);
      kick.send(m);
    });
  for (auto& t : starters) t.join();
  // THEN every chain runs to its end (a deadlock would stop them all), no callback overlapped another
  // of the same component, and some hops were delivered synchronously inside the other's write
  // ping handles the even seqs 0..kLast, pong the odd ones
  const int expected_ping = kChains * static_cast<int>(kLast / 2 + 1);
  const int expected_pong = kChains * static_cast<int>(kLast / 2);
  ASSERT_TRUE(eventually([&] { return ping.handled == expected_ping && pong.handled == expected_pong; }, 20s))
      << ping.handled << " of " << expected_ping << ", " << pong.handled << " of " << expected_pong;
  EXPECT_EQ(ping.overlaps.load(), 0);
  EXPECT_EQ(pong.overlaps.load(), 0);
  // Whether Fast DDS delivers a hop inside the other's write is up to its threads (under a loaded ctest -j2
  // it may not in a whole round): more single chains until one nests, so the nested case is always tested.
  for (int round = 0; pong.nested.load() == 0 && round < 50; ++round) {
    const int hp = ping.handled, hq = pong.handled;
    Msg m;
    m.seq(0);
    kick.send(m);
    ASSERT_TRUE(eventually(
        [&] {
          return ping.handled == hp + static_cast<int>(kLast / 2 + 1) &&
                 pong.handled == hq + static_cast<int>(kLast / 2);
        },
        20s));
  }
  EXPECT_EQ(ping.overlaps.load(), 0);
  EXPECT_EQ(pong.overlaps.load(), 0);
  EXPECT_GT(pong.nested.load(), 0)
      << "no hop was delivered synchronously in 50 more chains: the nested case went untested";
  std::printf("chain: ping inline %llu queued %llu, pong inline %llu queued %llu, nested hops %d\n",
              static_cast<unsigned long long>(ping.inline_runs()),
              static_cast<unsigned long long>(ping.inline_fallbacks()),
              static_cast<unsigned long long>(pong.inline_runs()),
              static_cast<unsigned long long>(pong.inline_fallbacks()), pong.nested.load());
  kick.shutdown();
  pong.shutdown();
  ping.shutdown();
}

TEST_F(InlineDispatchTest, ComponentPublishingToItselfFromAnInlineCallbackIsQueuedNotNested) {
  // GIVEN a component whose inline callback publishes to its own subscription
  constexpr std::uint64_t kLast = 300;
  SelfLoop loop(kLast);
  ASSERT_TRUE(up(loop, "loop"));
  ASSERT_TRUE(loop.pub.wait_for_matched(1, 5s));
  // WHEN it is started once
  Msg m;
  m.seq(0);
  ASSERT_TRUE(loop.pub.publish(m));
  // THEN it runs all kLast+1 hops (no self-deadlock), never nested inside itself
  ASSERT_TRUE(eventually([&] { return loop.handled == static_cast<int>(kLast + 1); }, 10s)) << loop.handled;
  EXPECT_EQ(loop.max_depth.load(), 1);
  EXPECT_GT(loop.inline_fallbacks(), 0u);
  loop.shutdown();
}
