// vk::Owned (engine/src/gpu_resources.h), without a device: every handle made is destroyed
// exactly once — when its owner goes, when it is replaced, and when a throw unwinds a
// half-built owner (the path a failed vkCreateGraphicsPipelines takes in Renderer::Impl's
// constructor: the layouts, fences and sampler made before it are members, released in
// reverse order before the Context).
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "gpu_resources.h"

namespace {

std::vector<uintptr_t> g_destroyed;

void recordDestroy(VkDevice, VkFence fence, const VkAllocationCallbacks*) {
  g_destroyed.push_back(reinterpret_cast<uintptr_t>(fence));
}
using Counted = engine::vk::Owned<VkFence, recordDestroy>;

Counted make(uintptr_t id) {
  return {VK_NULL_HANDLE, reinterpret_cast<VkFence>(id)};
}

struct HalfBuilt {
  Counted first, second, third;
  HalfBuilt() : first(make(1)), second(make(2)) { throw std::runtime_error("third failed"); }
};

TEST(OwnedHandles, AThrowInTheConstructorReleasesWhatWasMadeInReverseOrder) {
  g_destroyed.clear();
  EXPECT_THROW(HalfBuilt{}, std::runtime_error);
  EXPECT_EQ(g_destroyed, (std::vector<uintptr_t>{2, 1}));
}

TEST(OwnedHandles, MovesTransferOwnershipAndReplacementDestroysTheOld) {
  g_destroyed.clear();
  {
    Counted a = make(7);
    Counted b = std::move(a);
    EXPECT_EQ(a.get(), VkFence(VK_NULL_HANDLE));
    EXPECT_EQ(reinterpret_cast<uintptr_t>(b.get()), 7u);
    EXPECT_TRUE(g_destroyed.empty()) << "a move destroys nothing";
    b = make(8);
    EXPECT_EQ(g_destroyed, (std::vector<uintptr_t>{7}));
    Counted empty;
    empty.reset();  // nothing to destroy
    EXPECT_EQ(g_destroyed.size(), 1u);
  }
  EXPECT_EQ(g_destroyed, (std::vector<uintptr_t>{7, 8}));
}

}  // namespace
