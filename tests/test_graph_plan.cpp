// Render graph compilation without a device: ordering, culling, lifetimes, aliasing and the
// barriers derived from the access table.
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/graph/render_graph.hpp"

namespace ar {
namespace {

MemoryNeeds fixedNeeds(uint32_t) { return MemoryNeeds{1024, 256, 0x1}; }

int slotOf(const GraphPlan& plan, uint32_t pass) {
  auto it = std::find(plan.order.begin(), plan.order.end(), pass);
  return it == plan.order.end() ? -1 : static_cast<int>(it - plan.order.begin());
}

const PlannedBarrier* barrierFor(const GraphPlan& plan, uint32_t slot, ImageHandle image) {
  for (const auto& b : plan.barriers[slot])
    if (b.image == image.index) return &b;
  return nullptr;
}

TEST(GraphPlan, OrdersByDependencyNotDeclaration) {
  RenderGraph g(16, 16);
  auto a = g.createImage("a", {});
  auto b = g.createImage("b", {});
  auto out = g.createImage("out", {});
  // Declared consumer-first: the planner must still run producer, middle, consumer.
  g.addPass("consumer", PassType::Compute).read(b, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.addPass("middle", PassType::Compute).read(a, Access::StorageReadCompute).write(b, Access::StorageWriteCompute);
  g.addPass("producer", PassType::Compute).write(a, Access::StorageWriteCompute);
  g.markOutput(out);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok()) << plan.error().describe();
  ASSERT_EQ(plan->order, (std::vector<uint32_t>{2, 1, 0}));
}

TEST(GraphPlan, CullsPassesNothingUses) {
  RenderGraph g(16, 16);
  auto a = g.createImage("a", {});
  auto unused = g.createImage("unused", {});
  auto out = g.createImage("out", {});
  g.addPass("producer", PassType::Compute).write(a, Access::StorageWriteCompute);
  g.addPass("dead", PassType::Compute).read(a, Access::StorageReadCompute).write(unused, Access::StorageWriteCompute);
  g.addPass("final", PassType::Compute).read(a, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.addPass("side", PassType::Compute).sideEffect();
  g.markOutput(out);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok()) << plan.error().describe();
  EXPECT_FALSE(plan->culled[0]);
  EXPECT_TRUE(plan->culled[1]);
  EXPECT_FALSE(plan->culled[2]);
  EXPECT_FALSE(plan->culled[3]);
  EXPECT_EQ(slotOf(*plan, 1), -1);
  EXPECT_FALSE(plan->lifetimes[unused.index].used());
  EXPECT_EQ(plan->placements[unused.index].block, -1);
}

TEST(GraphPlan, LifetimesAndAliasing) {
  // gen -> t1 -> p1 -> t2 -> p2 -> t3 -> p3 -> out: t1 dies before t3 is born, so they alias;
  // t2 overlaps both and must not.
  RenderGraph g(16, 16);
  auto t1 = g.createImage("t1", {});
  auto t2 = g.createImage("t2", {});
  auto t3 = g.createImage("t3", {});
  auto out = g.createImage("out", {});
  g.addPass("gen", PassType::Compute).write(t1, Access::StorageWriteCompute);
  g.addPass("p1", PassType::Compute).read(t1, Access::StorageReadCompute).write(t2, Access::StorageWriteCompute);
  g.addPass("p2", PassType::Compute).read(t2, Access::StorageReadCompute).write(t3, Access::StorageWriteCompute);
  g.addPass("p3", PassType::Compute).read(t3, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.markOutput(out);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok()) << plan.error().describe();
  EXPECT_EQ(plan->lifetimes[t1.index].first, 0u);
  EXPECT_EQ(plan->lifetimes[t1.index].last, 1u);
  EXPECT_EQ(plan->lifetimes[t2.index].first, 1u);
  EXPECT_EQ(plan->lifetimes[t2.index].last, 2u);
  EXPECT_EQ(plan->lifetimes[t3.index].first, 2u);
  EXPECT_EQ(plan->lifetimes[t3.index].last, 3u);
  EXPECT_TRUE(plan->aliases(t1.index, t3.index));
  EXPECT_FALSE(plan->aliases(t1.index, t2.index));
  EXPECT_FALSE(plan->aliases(t2.index, t3.index));
  EXPECT_EQ(plan->placements[out.index].block, -1) << "outputs are persistent, never aliased";
  EXPECT_EQ(plan->unaliasedBytes, 3u * 1024u);
  EXPECT_EQ(plan->transientBytes, 2u * 1024u);

  auto noAlias = planGraph(g, fixedNeeds, PlanOptions{false});
  ASSERT_TRUE(noAlias.ok());
  EXPECT_FALSE(noAlias->aliases(t1.index, t3.index));
  EXPECT_EQ(noAlias->transientBytes, 3u * 1024u);
}

TEST(GraphPlan, AliasingRespectsMemoryTypesAndAlignment) {
  RenderGraph g(16, 16);
  auto t1 = g.createImage("t1", {});
  auto t2 = g.createImage("t2", {});
  auto out = g.createImage("out", {});
  g.addPass("a", PassType::Compute).write(t1, Access::StorageWriteCompute);
  g.addPass("b", PassType::Compute).read(t1, Access::StorageReadCompute).write(t2, Access::StorageWriteCompute);
  g.addPass("c", PassType::Compute).read(t2, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.markOutput(out);
  // Overlapping lifetimes, odd size and a large alignment: t2 must start at an aligned offset past t1.
  auto plan = planGraph(g, [&](uint32_t i) { return MemoryNeeds{i == t1.index ? 1000u : 700u, 512, 0x3}; });
  ASSERT_TRUE(plan.ok());
  EXPECT_FALSE(plan->aliases(t1.index, t2.index));
  EXPECT_EQ(plan->placements[t2.index].offset % 512, 0u);
  // Different memory-type sets never share a block.
  auto split = planGraph(g, [&](uint32_t i) { return MemoryNeeds{1024, 256, i == t1.index ? 0x1u : 0x2u}; });
  ASSERT_TRUE(split.ok());
  EXPECT_NE(split->placements[t1.index].block, split->placements[t2.index].block);
}

TEST(GraphPlan, ReadAfterWriteBarrier) {
  RenderGraph g(16, 16);
  auto a = g.createImage("a", {});
  auto out = g.createImage("out", {});
  g.addPass("w", PassType::Compute).write(a, Access::StorageWriteCompute);
  g.addPass("r", PassType::Compute).read(a, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.markOutput(out);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok());
  const PlannedBarrier* b = barrierFor(*plan, 1, a);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->srcStages, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
  EXPECT_EQ(b->srcAccess, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  EXPECT_EQ(b->dstStages, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
  EXPECT_EQ(b->dstAccess, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
  EXPECT_EQ(b->oldLayout, VK_IMAGE_LAYOUT_GENERAL);
  EXPECT_EQ(b->newLayout, VK_IMAGE_LAYOUT_GENERAL);
  // First use of a transient discards old contents.
  const PlannedBarrier* first = barrierFor(*plan, 0, a);
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->oldLayout, VK_IMAGE_LAYOUT_UNDEFINED);
  EXPECT_EQ(first->newLayout, VK_IMAGE_LAYOUT_GENERAL);
}

TEST(GraphPlan, SecondReaderInSameLayoutNeedsNoBarrierButOtherStageDoes) {
  RenderGraph g(16, 16);
  auto a = g.createImage("a", {});
  auto o1 = g.createImage("o1", {});
  auto o2 = g.createImage("o2", {});
  auto o3 = g.createImage("o3", {VK_FORMAT_R32G32B32A32_SFLOAT});
  g.addPass("w", PassType::Compute).write(a, Access::StorageWriteCompute);
  g.addPass("r1", PassType::Compute).read(a, Access::StorageReadCompute).write(o1, Access::StorageWriteCompute);
  g.addPass("r2", PassType::Compute).read(a, Access::StorageReadCompute).write(o2, Access::StorageWriteCompute);
  g.addPass("r3", PassType::Raster).read(a, Access::SampledReadFragment).colorAttachment(o3);
  g.markOutput(o1);
  g.markOutput(o2);
  g.markOutput(o3);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok()) << plan.error().describe();
  EXPECT_NE(barrierFor(*plan, 1, a), nullptr);
  EXPECT_EQ(barrierFor(*plan, 2, a), nullptr) << "read after read in the same layout and stage";
  const PlannedBarrier* t = barrierFor(*plan, 3, a);
  ASSERT_NE(t, nullptr) << "layout change GENERAL -> SHADER_READ_ONLY";
  EXPECT_EQ(t->oldLayout, VK_IMAGE_LAYOUT_GENERAL);
  EXPECT_EQ(t->newLayout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  EXPECT_EQ(t->dstStages, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT);
  EXPECT_TRUE(t->srcStages & VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
  const PlannedBarrier* c = barrierFor(*plan, 3, o3);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->newLayout, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
}

TEST(GraphPlan, WriteAfterWriteAndReadModifyWrite) {
  RenderGraph g(16, 16);
  auto a = g.createImage("a", {});
  auto out = g.createImage("out", {});
  g.addPass("clear", PassType::Transfer).write(a, Access::TransferWrite);
  g.addPass("accumulate", PassType::Compute).write(a, Access::StorageReadWriteCompute);
  g.addPass("final", PassType::Compute).read(a, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.markOutput(out);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(plan->order, (std::vector<uint32_t>{0, 1, 2}));
  const PlannedBarrier* b = barrierFor(*plan, 1, a);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->srcAccess, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  EXPECT_EQ(b->oldLayout, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  EXPECT_EQ(b->newLayout, VK_IMAGE_LAYOUT_GENERAL);
  EXPECT_EQ(b->dstAccess, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
  const PlannedBarrier* r = barrierFor(*plan, 2, a);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->srcAccess, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
}

TEST(GraphPlan, WriteAfterReadThroughAliasing) {
  // t1's last reader (p1) must finish before t3, placed in the same memory, is written.
  RenderGraph g(16, 16);
  auto t1 = g.createImage("t1", {});
  auto t2 = g.createImage("t2", {});
  auto t3 = g.createImage("t3", {});
  auto out = g.createImage("out", {});
  g.addPass("gen", PassType::Compute).write(t1, Access::StorageWriteCompute);
  g.addPass("p1", PassType::Raster).read(t1, Access::SampledReadFragment).colorAttachment(t2);
  g.addPass("p2", PassType::Compute).read(t2, Access::StorageReadCompute).write(t3, Access::StorageWriteCompute);
  g.addPass("p3", PassType::Compute).read(t3, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.markOutput(out);
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok());
  ASSERT_TRUE(plan->aliases(t1.index, t3.index));
  const PlannedBarrier* b = barrierFor(*plan, 2, t3);
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(b->srcStages & VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT) << "WAR on the aliased memory";
  EXPECT_EQ(b->oldLayout, VK_IMAGE_LAYOUT_UNDEFINED);
}

TEST(GraphPlan, ImportedImageTransitionsToPromisedLayout) {
  RenderGraph g(16, 16);
  ImportedImageDesc host{};
  host.format = VK_FORMAT_R32_SFLOAT;
  host.width = host.height = 16;
  host.initial = ExternalState{VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};
  host.final = externalStateOf(Access::SampledReadFragment);
  auto in = g.importImage("host.in", host);
  auto out = g.createImage("out", {});
  g.addPass("use", PassType::Compute).read(in, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
  g.markOutput(out, externalStateOf(Access::SampledReadCompute));
  auto plan = planGraph(g, fixedNeeds);
  ASSERT_TRUE(plan.ok());
  const PlannedBarrier* first = barrierFor(*plan, 0, in);
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->oldLayout, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  EXPECT_EQ(first->srcAccess, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  EXPECT_EQ(first->newLayout, VK_IMAGE_LAYOUT_GENERAL);
  bool sawIn = false, sawOut = false;
  for (const auto& b : plan->finalBarriers) {
    if (b.image == in.index) {
      sawIn = true;
      EXPECT_EQ(b.newLayout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
      EXPECT_EQ(b.dstStages, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT);
    }
    if (b.image == out.index) {
      sawOut = true;
      EXPECT_EQ(b.srcAccess, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
      EXPECT_EQ(b.newLayout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    }
  }
  EXPECT_TRUE(sawIn);
  EXPECT_TRUE(sawOut);
}

TEST(GraphPlan, RejectsADeclaredDirectionThatContradictsTheAccess) {
  struct Case {
    bool asRead;
    Access access;
    bool ok;
  };
  const Case cases[] = {{true, Access::StorageReadCompute, true},     {true, Access::StorageWriteCompute, false},
                        {true, Access::StorageReadWriteCompute, false}, {true, Access::TransferWrite, false},
                        {false, Access::StorageWriteCompute, true},   {false, Access::StorageReadWriteCompute, true},
                        {false, Access::StorageReadCompute, false},    {false, Access::SampledReadCompute, false}};
  for (const Case& c : cases) {
    RenderGraph g(16, 16);
    auto a = g.createImage("a", {});
    auto out = g.createImage("out", {});
    g.addPass("producer", PassType::Compute).write(a, Access::StorageWriteCompute);
    auto p = g.addPass("checked", PassType::Compute);
    if (c.asRead) p.read(a, c.access);
    else p.write(a, c.access);
    p.write(out, Access::StorageWriteCompute);
    g.markOutput(out);
    auto plan = planGraph(g, fixedNeeds);
    SCOPED_TRACE(std::string(c.asRead ? "read(" : "write(") + accessInfo(c.access).name + ")");
    ASSERT_EQ(plan.ok(), c.ok) << (plan.ok() ? std::string("accepted") : plan.error().describe());
    if (!c.ok) {
      EXPECT_EQ(plan.error().code, ErrorCode::InvalidGraph);
      EXPECT_NE(plan.error().message.find("'checked' declares"), std::string::npos) << plan.error().message;
    }
  }
}

TEST(GraphPlan, RejectsCyclesAndReadsOfUnwrittenImages) {
  {
    RenderGraph g(8, 8);
    auto x = g.createImage("x", {});
    auto y = g.createImage("y", {});
    g.addPass("a", PassType::Compute).read(x, Access::StorageReadCompute).write(y, Access::StorageWriteCompute);
    g.addPass("b", PassType::Compute).read(y, Access::StorageReadCompute).write(x, Access::StorageWriteCompute).sideEffect();
    auto plan = planGraph(g, fixedNeeds);
    ASSERT_FALSE(plan.ok());
    EXPECT_EQ(plan.error().code, ErrorCode::InvalidGraph);
    EXPECT_NE(plan.error().message.find("cycle"), std::string::npos) << plan.error().message;
  }
  {
    RenderGraph g(8, 8);
    auto x = g.createImage("never-written", {});
    auto out = g.createImage("out", {});
    g.addPass("a", PassType::Compute).read(x, Access::StorageReadCompute).write(out, Access::StorageWriteCompute);
    g.markOutput(out);
    auto plan = planGraph(g, fixedNeeds);
    ASSERT_FALSE(plan.ok());
    EXPECT_NE(plan.error().message.find("never-written"), std::string::npos) << plan.error().message;
  }
  {
    RenderGraph g(8, 8);
    auto x = g.createImage("x", {});
    g.addPass("a", PassType::Compute).read(x, Access::SampledReadCompute).write(x, Access::StorageWriteCompute).sideEffect();
    auto plan = planGraph(g, fixedNeeds);
    ASSERT_FALSE(plan.ok()) << "two layouts at once";
  }
}

} // namespace
} // namespace ar
