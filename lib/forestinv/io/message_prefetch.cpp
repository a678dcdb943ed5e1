#include "forestinv/io/message_prefetch.hpp"

namespace forestinv::io {

MessagePrefetch::MessagePrefetch(SurveyReader& reader) : reader_(reader), thread_([this] { Run(); }) {}

MessagePrefetch::~MessagePrefetch() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

bool MessagePrefetch::Next(LogMessage* message) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !queue_.empty() || done_; });
  if (queue_.empty()) {
    if (error_) std::rethrow_exception(error_);
    return false;
  }
  *message = std::move(queue_.front());
  queue_.pop_front();
  if (message->kind == LogMessage::Kind::kScan) --scans_;
  lock.unlock();
  changed_.notify_all();
  return true;
}

void MessagePrefetch::Run() {
  try {
    LogMessage message;
    while (reader_.Next(&message)) {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return stop_ || (scans_ < kScansAhead && queue_.size() < kMessagesAhead); });
      if (stop_) return;
      if (message.kind == LogMessage::Kind::kScan) ++scans_;
      queue_.push_back(std::move(message));
      message = LogMessage();
      lock.unlock();
      changed_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
}

}  // namespace forestinv::io
