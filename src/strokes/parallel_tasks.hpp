// Splitting independent CPU work of the stroke stages (anchors to warp, layers to trace, impressionist
// strokes to colour, orient and clip) across the machine's cores. Each task writes only its own
// results, and callers combine them in task order, so the outcome is the same on any number of
// threads and under any scheduling.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace impasto {

// Worker threads owned by a painter (FramePainter, a PostProcess): started with it and ended with it,
// so that a frame's parallel work neither starts threads nor gives their memory (allocator arenas,
// scratch buffers) back and faults it in again. Jobs run in the order they are queued.
class WorkerPool {
public:
    // `threads` in all, the caller's included: 0 = the machine's cores, at most 8; 1 = no workers.
    explicit WorkerPool(size_t threads = 0) {
        if (threads == 0) threads = std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 8);
        for (size_t i = 1; i < std::min<size_t>(threads, 64); ++i)
            workers_.emplace_back([this] {
                worker() = true;
                for (;;) {
                    std::function<void()> job;
                    {
                        std::unique_lock<std::mutex> lock(mutex_);
                        wake_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
                        if (jobs_.empty()) return;  // stopping, and nothing left to do
                        job = std::move(jobs_.front());
                        jobs_.pop_front();
                    }
                    job();
                }
            });
    }
    ~WorkerPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : workers_) t.join();
    }
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    size_t threads() const { return workers_.size() + 1; }
    static bool onWorker() { return worker(); }

    void submit(std::function<void()> job) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            jobs_.push_back(std::move(job));
        }
        wake_.notify_one();
    }

private:
    static bool& worker() {
        static thread_local bool flag = false;
        return flag;
    }

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<std::function<void()>> jobs_;
    bool stop_ = false;
    std::vector<std::thread> workers_;
};

namespace detail {
inline WorkerPool*& currentPool() {
    static thread_local WorkerPool* pool = nullptr;
    return pool;
}
}  // namespace detail

// The pool the stroke stages split their work over on this thread, while this lives; without one
// they run on the calling thread alone.
class UsePool {
public:
    explicit UsePool(WorkerPool& pool) : previous_(detail::currentPool()) { detail::currentPool() = &pool; }
    ~UsePool() { detail::currentPool() = previous_; }
    UsePool(const UsePool&) = delete;
    UsePool& operator=(const UsePool&) = delete;

private:
    WorkerPool* previous_;
};

// Threads worth starting for `items` pieces of work when each thread should get at least
// `minPerThread` of them: 1 .. the current pool's threads.
inline size_t workerCount(size_t items, size_t minPerThread) {
    const WorkerPool* pool = detail::currentPool();
    return std::clamp<size_t>(minPerThread ? items / minPerThread : items, 1, pool ? pool->threads() : 1);
}

// Calls fn(i) once for each i in [0, count), on up to `threads` threads (the calling one and pool
// workers), each taking the next unclaimed i in increasing order; returns when all are done. Put
// the longest tasks first. The first exception thrown (lowest i) is rethrown here. Called from a
// task itself, it runs everything on that thread.
//
// A helper may start late, behind another job on its worker (the impressionist mesh's passes, while the
// shading's chunks run beside the mesh): one that starts when the tasks are all claimed does nothing,
// and this call waits only for the helpers that claimed some, so it never stands idle behind an
// unrelated job.
//
// A task whose result has a slot beside the other tasks' (a vector or a count per task) fills a local
// and stores it once: neighbouring slots share a cache line, which threads writing them with every
// item (a vector's end with every push) would take from each other each time.
template <class Fn>
void forEachTask(size_t count, size_t threads, Fn&& fn) {
    WorkerPool* pool = WorkerPool::onWorker() ? nullptr : detail::currentPool();
    threads = std::max<size_t>(1, std::min({threads, count, pool ? pool->threads() : size_t(1)}));
    if (threads == 1) {
        for (size_t i = 0; i < count; ++i) fn(i);
        return;
    }
    // What a helper touches after this call may have returned: kept alive by the helpers' own copies.
    struct Shared {
        std::atomic<size_t> next{0};
        std::mutex mutex;
        std::condition_variable finished;
        size_t active = 0;    // helpers between their start and their end
        bool closed = false;  // this call has claimed its last task: helpers starting now do nothing
    };
    const auto shared = std::make_shared<Shared>();
    std::vector<std::exception_ptr> errors(count);
    // Reached by a helper only while it is counted active, which this call waits out before returning.
    const auto run = [&] {
        for (size_t i; (i = shared->next.fetch_add(1)) < count;) {
            try {
                fn(i);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    };
    for (size_t t = 1; t < threads; ++t)
        pool->submit([shared, &run] {
            {
                std::lock_guard<std::mutex> lock(shared->mutex);
                if (shared->closed) return;
                ++shared->active;
            }
            run();
            std::lock_guard<std::mutex> lock(shared->mutex);
            if (--shared->active == 0) shared->finished.notify_one();
        });
    run();
    {
        std::unique_lock<std::mutex> lock(shared->mutex);
        shared->closed = true;
        shared->finished.wait(lock, [&] { return shared->active == 0; });
    }
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

// How many items ahead forEachItem's `ahead` looks.
constexpr size_t kItemsAhead = 16;

// fn(item) for every item of a vector or span, in chunks of `chunk` that the threads take as they come
// free; fn must touch nothing but its item (and read-only data). ahead(item) is called for the item
// kItemsAhead places on in the chunk before fn(item), for a pass whose items each read memory at a place
// of their own (the strokes' texels, in their random drawing order): it can start those reads (prefetch),
// so they are under way by the time fn needs them.
template <class Items, class Ahead, class Fn>
void forEachItem(Items& items, size_t chunk, Ahead&& ahead, Fn&& fn) {
    const size_t chunks = (items.size() + chunk - 1) / chunk;
    forEachTask(chunks, workerCount(items.size(), chunk), [&](size_t c) {
        const size_t begin = c * chunk, end = std::min(items.size(), (c + 1) * chunk);
        for (size_t i = begin; i < std::min(end, begin + kItemsAhead); ++i) ahead(items[i]);
        for (size_t i = begin; i < end; ++i) {
            if (i + kItemsAhead < end) ahead(items[i + kItemsAhead]);
            fn(items[i]);
        }
    });
}

template <class Items, class Fn>
void forEachItem(Items& items, size_t chunk, Fn&& fn) {
    forEachItem(items, chunk, [](const auto&) {}, std::forward<Fn>(fn));
}

}  // namespace impasto
