// A model call on a worker thread, waited for until the turn's deadline:
// whatever the model does (answers late, never, or in a trickle), the turn
// thread has its answer or a kDeadlineExceeded by then, and the local module
// answers. A streamed reply passes its sentences on through Say() while the
// call is still wanted; once the call is given up nothing more is passed on,
// so a late reply is never spoken. A call given up is cancelled (its HTTP
// exchange closed, which frees the server) unless its late answer is still
// of use (vision: `on_late`).
//
// One call at a time per module: while a given-up call is still running, the
// next one is answered on board at once (kDeadlineExceeded, "still busy"),
// so a slow server is not sent a pile of requests.
//
// Private to scadas_backend_openai.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "scadas/core/status.hpp"

namespace scadas::llm {

using SteadyTime = std::chrono::steady_clock::time_point;

// The cancellation of the call this thread runs for a DeadlineCall (null on
// any other thread): the HTTP client stops its exchange and retries when set.
std::shared_ptr<const std::atomic<bool>> CurrentCancel();

namespace detail {
void SetCurrentCancel(std::shared_ptr<const std::atomic<bool>> c);
}  // namespace detail

template <typename T>
class DeadlineCall {
 public:
  using Say = std::function<void(const std::string&)>;
  DeadlineCall() = default;
  DeadlineCall(const DeadlineCall&) = delete;
  DeadlineCall& operator=(const DeadlineCall&) = delete;
  ~DeadlineCall() {
    if (state_) state_->cancel->store(true);
    if (thread_.joinable()) thread_.join();
  }

  // Runs `call` (which may pass sentences to the Say this returns through
  // `say_through`) and waits until `by`; once a sentence has been passed on
  // the driver is hearing the answer, and the rest may take until `tail_by`.
  // `on_late` receives the answer of a call given up, when it comes.
  Result<T> Run(std::function<Result<T>(const Say& say)> call, SteadyTime by, SteadyTime tail_by,
                Say say = nullptr, std::function<void(Result<T>)> on_late = nullptr) {
    if (thread_.joinable()) {
      {
        std::lock_guard<std::mutex> lock(state_->mu);
        if (!state_->done)
          return Status::DeadlineExceeded("still busy with an answer it was too slow to give");
      }
      thread_.join();
    }
    if (std::chrono::steady_clock::now() >= by)
      return Status::DeadlineExceeded("no time was left in the turn to ask it");
    auto st = std::make_shared<State>();
    st->say = std::move(say);
    st->on_late = std::move(on_late);
    state_ = st;
    thread_ = std::thread([st, call = std::move(call)] {
      detail::SetCurrentCancel(st->cancel);
      Say gated = [st](const std::string& s) {
        std::lock_guard<std::mutex> lock(st->mu);
        if (st->given_up || !st->say) return;
        st->spoke = true;
        st->say(s);
        st->cv.notify_all();
      };
      Result<T> r = call(gated);
      std::function<void(Result<T>)> late;
      {
        std::lock_guard<std::mutex> lock(st->mu);
        st->done = true;
        if (st->given_up) {
          late = st->on_late;
        } else {
          st->result.emplace(std::move(r));
        }
        st->cv.notify_all();
      }
      if (late) late(std::move(r));
      detail::SetCurrentCancel(nullptr);
    });
    std::unique_lock<std::mutex> lock(st->mu);
    st->cv.wait_until(lock, by, [&] { return st->done || st->spoke; });
    if (!st->done && st->spoke) st->cv.wait_until(lock, tail_by, [&] { return st->done; });
    if (st->done) return std::move(*st->result);
    st->given_up = true;
    if (!st->on_late) st->cancel->store(true);
    return Status::DeadlineExceeded(st->spoke ? "its reply stopped coming before it was whole"
                                              : "it did not answer in the time the turn had");
  }

 private:
  struct State {
    std::mutex mu;
    std::condition_variable cv;
    bool done = false, spoke = false, given_up = false;
    std::optional<Result<T>> result;
    Say say;
    std::function<void(Result<T>)> on_late;
    std::shared_ptr<std::atomic<bool>> cancel = std::make_shared<std::atomic<bool>>(false);
  };
  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace scadas::llm
