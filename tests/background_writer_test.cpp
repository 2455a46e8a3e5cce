#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "renderer/film/background_writer.h"

using namespace drt;

TEST(BackgroundWriter, RunsJobsInOrderOffTheCallersThread) {
    std::vector<int> order;
    std::thread::id caller = std::this_thread::get_id(), ran;
    {
        BackgroundWriter w(2);
        for (int i = 0; i < 50; ++i)
            w.submit([&, i] {
                order.push_back(i);
                ran = std::this_thread::get_id();
            });
        w.finish();
    }
    ASSERT_EQ(order.size(), 50u);
    for (int i = 0; i < 50; ++i)
        EXPECT_EQ(order[size_t(i)], i);
    EXPECT_NE(ran, caller);
}

TEST(BackgroundWriter, SubmitWaitsWhileTheQueueIsFull) {
    // A depth of 1: one job running and one waiting; the third submit waits until the first ends.
    std::atomic<bool> release{false};
    std::atomic<int> started{0};
    BackgroundWriter w(1);
    auto slow = [&] {
        ++started;
        while (!release)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    };
    w.submit(slow);
    while (started == 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    w.submit(slow); // (queued)
    std::atomic<bool> third{false};
    std::thread t([&] {
        w.submit([] {});
        third = true;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_FALSE(third) << "a third job was queued behind a full queue";
    release = true;
    t.join();
    w.finish();
    EXPECT_TRUE(third);
    EXPECT_EQ(started, 2);
}

TEST(BackgroundWriter, FirstErrorIsRethrownAndStopsTheQueue) {
    BackgroundWriter w(4);
    std::atomic<int> after{0};
    std::atomic<bool> go{false};
    w.submit([&] {
        while (!go)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        throw std::runtime_error("disk full");
    });
    w.submit([&] { ++after; }); // (queued behind the failing job)
    go = true;
    try {
        w.finish();
        FAIL() << "finish did not rethrow";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "disk full");
    }
    EXPECT_EQ(after, 0); // (nothing runs after a failure)
    w.finish();          // (reported once)
}
