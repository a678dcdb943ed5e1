#pragma once
// Reads a SurveyReader on a thread of its own into a bounded queue (at most
// kScansAhead scans and kMessagesAhead messages ahead): decompressing and
// decoding the next scans overlaps the caller's work on this one. Next()
// hands the messages out in the reader's order, so a consumer gets the same
// result as reading directly; an error the reader threw is rethrown by
// Next() in its place, after the messages before it. The destructor stops
// and joins the thread (the reader may be left part-read).
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

class MessagePrefetch {
 public:
  static constexpr size_t kScansAhead = 3, kMessagesAhead = 4096;

  // The reader must outlive the prefetch and not be read by anyone else meanwhile.
  explicit MessagePrefetch(SurveyReader& reader);
  ~MessagePrefetch();
  MessagePrefetch(const MessagePrefetch&) = delete;
  MessagePrefetch& operator=(const MessagePrefetch&) = delete;

  // The next message in the reader's order; false at the end.
  bool Next(LogMessage* message);

 private:
  void Run();

  SurveyReader& reader_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<LogMessage> queue_;
  size_t scans_ = 0;
  bool stop_ = false, done_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once everything above is constructed
};

}  // namespace forestinv::io
