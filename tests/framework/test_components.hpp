// Generic test components: send or collect any topic type on the local topic `topic`.
#pragma once

#include <mutex>
#include <vector>

#include "snnpilot/framework/component.hpp"

namespace snnpilot::test {

using namespace snnpilot::framework;

/// Publishes T on `topic` when asked.
template <class T>
class Sender : public Component {
 public:
  explicit Sender(QosProfile qos, std::string topic = "topic") : qos_(qos), topic_(std::move(topic)) {}
  bool send(const T& m) { return pub.publish(m); }
  Publisher<T> pub;

 protected:
  void on_configure() override { pub = create_publisher<T>(topic_, qos_); }

 private:
  QosProfile qos_;
  std::string topic_;
};

/// Collects every T on `topic`.
template <class T>
class Collector : public Component {
 public:
  explicit Collector(QosProfile qos, std::string topic = "topic") : qos_(qos), topic_(std::move(topic)) {}
  std::vector<T> got() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return got_;
  }
  std::size_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return got_.size();
  }

 protected:
  void on_configure() override {
    create_subscription<T>(topic_, qos_, [this](const T& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      got_.push_back(m);
    });
  }

 private:
  QosProfile qos_;
  std::string topic_;
  mutable std::mutex mutex_;
  std::vector<T> got_;
};

}  // namespace snnpilot::test
