// forEachTask over a WorkerPool: every task once, the lowest task's error rethrown, and a call whose
// helper waits in the queue behind another job returns without waiting for it.
#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "strokes/parallel_tasks.hpp"

using namespace impasto;

TEST(ParallelTasks, EveryTaskOnceAndTheLowestErrorRethrown) {
    WorkerPool pool(2);
    UsePool use(pool);
    std::vector<std::atomic<int>> runs(1000);
    forEachTask(runs.size(), 2, [&](size_t i) { ++runs[i]; });
    for (size_t i = 0; i < runs.size(); ++i) ASSERT_EQ(runs[i].load(), 1) << "task " << i;
    try {
        forEachTask(100, 2, [&](size_t i) {
            if (i == 17 || i == 60) throw std::runtime_error("task " + std::to_string(i));
        });
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "task 17");
    }
}

// The impressionist move runs its own splits while the pool's other thread makes the fields: with that
// thread held, the calling thread does every task itself and goes on; the helper, when it starts, finds
// nothing left and touches nothing of the call's.
TEST(ParallelTasks, AHelperQueuedBehindAnotherJobIsNotWaitedFor) {
    WorkerPool pool(2);
    UsePool use(pool);
    std::promise<void> release;
    std::shared_future<void> released = release.get_future().share();
    std::promise<void> holding;
    pool.submit([released, &holding] {
        holding.set_value();
        released.wait();
    });
    holding.get_future().wait();  // the worker is taken, for 2 s at most (a call that waited for it fails)
    std::thread watchdog([&release] {
        std::this_thread::sleep_for(std::chrono::seconds(2));
        release.set_value();
    });
    const std::thread::id caller = std::this_thread::get_id();
    for (int call = 0; call < 3; ++call) {
        std::vector<int> onCaller(64, 0);
        const auto t0 = std::chrono::steady_clock::now();
        forEachTask(onCaller.size(), 2, [&](size_t i) { onCaller[i] = std::this_thread::get_id() == caller; });
        EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1)) << "call " << call;
        for (size_t i = 0; i < onCaller.size(); ++i) ASSERT_EQ(onCaller[i], 1) << "call " << call << ", task " << i;
    }
    watchdog.join();
    // With the worker free again its queued helpers run (and do nothing), and a new call shares out.
    std::vector<std::atomic<int>> runs(256);
    forEachTask(runs.size(), 2, [&](size_t i) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        ++runs[i];
    });
    for (size_t i = 0; i < runs.size(); ++i) ASSERT_EQ(runs[i].load(), 1) << "task " << i;
}

// forEachItem's look-ahead: every item is looked at once, ahead of its own call and on the thread that
// makes it (within its chunk), on one thread and on two, for chunks that end short of the look-ahead
// and for one smaller than it.
TEST(ParallelTasks, EveryItemLookedAtOnceBeforeItsCall) {
    for (const size_t threads : {1, 2}) {
        WorkerPool pool(threads);
        UsePool use(pool);
        for (const size_t count : {size_t(5), size_t(10000)}) {
            std::vector<int> items(count);
            std::vector<std::atomic<int>> looked(count), aheadOfCall(count);
            forEachItem(
                items, 4096, [&](const int& item) { ++looked[size_t(&item - items.data())]; },
                [&](int& item) {
                    const size_t i = size_t(&item - items.data());
                    aheadOfCall[i] = looked[i].load();
                });
            for (size_t i = 0; i < count; ++i) {
                ASSERT_EQ(looked[i].load(), 1) << threads << " threads, item " << i << " of " << count;
                ASSERT_EQ(aheadOfCall[i].load(), 1) << threads << " threads, item " << i << " of " << count;
            }
        }
    }
}
