//! Query pools: GPU timestamps (vkCmdWriteTimestamp, scaled by timestampPeriod), pipeline
//! statistics (SPEC D6) and occlusion queries (samples that passed, for depth peeling's end
//! test).

use std::sync::Arc;

use ash::vk;

use super::command::Commands;
use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// The pipeline statistics Ashlar collects, in the order results come back.
pub const STATISTICS: [(vk::QueryPipelineStatisticFlags, &str); 6] = [
    (
        vk::QueryPipelineStatisticFlags::INPUT_ASSEMBLY_VERTICES,
        "input_assembly_vertices",
    ),
    (
        vk::QueryPipelineStatisticFlags::INPUT_ASSEMBLY_PRIMITIVES,
        "input_assembly_primitives",
    ),
    (
        vk::QueryPipelineStatisticFlags::VERTEX_SHADER_INVOCATIONS,
        "vertex_shader_invocations",
    ),
    (
        vk::QueryPipelineStatisticFlags::CLIPPING_INVOCATIONS,
        "clipping_invocations",
    ),
    (
        vk::QueryPipelineStatisticFlags::CLIPPING_PRIMITIVES,
        "clipping_primitives",
    ),
    (
        vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS,
        "fragment_shader_invocations",
    ),
];

/// What a pool measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QueryKind {
    /// GPU timestamps.
    Timestamp,
    /// The [`STATISTICS`] counters.
    PipelineStatistics,
    /// Samples passing the depth and stencil tests (GL: GL_SAMPLES_PASSED): exact where the
    /// device has `occlusionQueryPrecise` (then enabled), else exact only at zero (any
    /// non-zero value means some passed).
    Occlusion,
}

/// Counters of one pipeline-statistics query.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct PipelineStatistics {
    /// Vertices read by input assembly.
    pub input_assembly_vertices: u64,
    /// Primitives assembled.
    pub input_assembly_primitives: u64,
    /// Vertex shader invocations.
    pub vertex_shader_invocations: u64,
    /// Primitives reaching the clipper.
    pub clipping_invocations: u64,
    /// Primitives leaving the clipper.
    pub clipping_primitives: u64,
    /// Fragment shader invocations.
    pub fragment_shader_invocations: u64,
}

/// A `VkQueryPool`, destroyed in `Drop`; its owner keeps it alive past the submissions that
/// write it (results are read after waiting for them).
pub struct QueryPool {
    device: Arc<Device>,
    raw: vk::QueryPool,
    kind: QueryKind,
    count: u32,
}

impl QueryPool {
    /// A pool of `count` queries; an error naming the feature when the device lacks it.
    pub fn new(device: &Arc<Device>, kind: QueryKind, count: u32) -> Result<Self> {
        let features = device.features();
        let mut info = vk::QueryPoolCreateInfo::default().query_count(count.max(1));
        match kind {
            QueryKind::Timestamp => {
                if !features.timestamps {
                    return Err(device.unsupported(
                        "timestamps (timestampValidBits of the graphics queue)",
                        "GPU timing",
                    ));
                }
                info = info.query_type(vk::QueryType::TIMESTAMP);
            }
            QueryKind::PipelineStatistics => {
                if !features.pipeline_statistics_query {
                    return Err(
                        device.unsupported("pipelineStatisticsQuery", "pipeline statistics")
                    );
                }
                let flags = STATISTICS
                    .iter()
                    .fold(vk::QueryPipelineStatisticFlags::empty(), |acc, (f, _)| {
                        acc | *f
                    });
                info = info
                    .query_type(vk::QueryType::PIPELINE_STATISTICS)
                    .pipeline_statistics(flags);
            }
            // Occlusion queries (without the precise flag) are core Vulkan.
            QueryKind::Occlusion => info = info.query_type(vk::QueryType::OCCLUSION),
        }
        // SAFETY: valid create info; the feature the type needs was checked.
        let raw =
            unsafe { device.handle().create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        device.set_name(raw, &format!("{kind:?} queries"));
        Ok(Self {
            device: Arc::clone(device),
            raw,
            kind,
            count: count.max(1),
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::QueryPool {
        self.raw
    }

    /// What it measures.
    pub fn kind(&self) -> QueryKind {
        self.kind
    }

    /// Number of queries.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Records a reset of every query (outside a render pass), before they are written.
    pub fn reset(&self, commands: &mut Commands) -> Result<()> {
        let cmd = commands.cmd()?;
        // SAFETY: `cmd` records outside a render pass; the range is the whole pool.
        unsafe {
            self.device
                .handle()
                .cmd_reset_query_pool(cmd, self.raw, 0, self.count)
        };
        Ok(())
    }

    fn check_index(&self, index: u32) -> Result<()> {
        if index < self.count {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                what: "query index".into(),
                value: index.to_string(),
                expected: format!("below the pool's {} queries", self.count),
            })
        }
    }

    /// Records a timestamp after all earlier commands reached `stage`.
    pub(crate) fn write_timestamp(
        &self,
        cmd: vk::CommandBuffer,
        index: u32,
        stage: vk::PipelineStageFlags,
    ) -> Result<()> {
        self.check_index(index)?;
        if self.kind != QueryKind::Timestamp {
            return Err(Error::Usage(
                "write_timestamp needs a timestamp pool".into(),
            ));
        }
        // SAFETY: the query was reset (the caller's contract, checked by validation) and the
        // queue supports timestamps (checked at creation).
        unsafe {
            self.device
                .handle()
                .cmd_write_timestamp(cmd, stage, self.raw, index)
        };
        Ok(())
    }

    pub(crate) fn begin(&self, cmd: vk::CommandBuffer, index: u32) -> Result<()> {
        self.check_index(index)?;
        // Exact sample counts where the device offers them; otherwise only zero is exact.
        let flags = if self.kind == QueryKind::Occlusion
            && self.device.features().occlusion_query_precise
        {
            vk::QueryControlFlags::PRECISE
        } else {
            vk::QueryControlFlags::empty()
        };
        // SAFETY: a pipeline-statistics or occlusion pool with the query reset; begun and
        // ended in one subpass by the caller (`Pass`); PRECISE only with
        // occlusionQueryPrecise enabled.
        unsafe {
            self.device
                .handle()
                .cmd_begin_query(cmd, self.raw, index, flags)
        };
        Ok(())
    }

    pub(crate) fn end(&self, cmd: vk::CommandBuffer, index: u32) -> Result<()> {
        self.check_index(index)?;
        // SAFETY: ends the query begun by `begin`.
        unsafe { self.device.handle().cmd_end_query(cmd, self.raw, index) };
        Ok(())
    }

    /// Results of queries `first..first + count`, `N` 64-bit values each. ash takes the query
    /// count from the slice length, so one `[u64; N]` per query.
    fn results<const N: usize>(&self, first: u32, count: u32) -> Result<Vec<[u64; N]>> {
        if u64::from(first) + u64::from(count) > u64::from(self.count) {
            return Err(Error::OutOfRange {
                what: "query range".into(),
                value: format!("{first}..{}", u64::from(first) + u64::from(count)),
                expected: format!("inside the pool's {} queries", self.count),
            });
        }
        let mut data = vec![[0u64; N]; count as usize];
        if count == 0 {
            return Ok(data);
        }
        // SAFETY: the range lies in the pool; each element is one query's N 64-bit values
        // (stride size_of::<[u64; N]>); WAIT returns once the submitted writes are available.
        unsafe {
            self.device.handle().get_query_pool_results(
                self.raw,
                first,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        Ok(data)
    }

    /// Timestamps `first..first + count` in nanoseconds (raw ticks × timestampPeriod).
    /// Call after the submission that wrote them completed.
    pub fn timestamps_ns(&self, first: u32, count: u32) -> Result<Vec<f64>> {
        if self.kind != QueryKind::Timestamp {
            return Err(Error::Usage("timestamps_ns needs a timestamp pool".into()));
        }
        let period = f64::from(self.device.info().limits.timestamp_period);
        Ok(self
            .results::<1>(first, count)?
            .into_iter()
            .map(|[t]| t as f64 * period)
            .collect())
    }

    /// Samples passed of occlusion queries `first..first + count` (0 exactly when no sample
    /// passed). Call after the submission that wrote them completed.
    pub fn samples_passed(&self, first: u32, count: u32) -> Result<Vec<u64>> {
        if self.kind != QueryKind::Occlusion {
            return Err(Error::Usage(
                "samples_passed needs an occlusion pool".into(),
            ));
        }
        Ok(self
            .results::<1>(first, count)?
            .into_iter()
            .map(|[n]| n)
            .collect())
    }

    /// Pipeline statistics of queries `first..first + count`.
    pub fn statistics(&self, first: u32, count: u32) -> Result<Vec<PipelineStatistics>> {
        if self.kind != QueryKind::PipelineStatistics {
            return Err(Error::Usage(
                "statistics needs a pipeline-statistics pool".into(),
            ));
        }
        Ok(self
            .results::<6>(first, count)?
            .into_iter()
            .map(|v| PipelineStatistics {
                input_assembly_vertices: v[0],
                input_assembly_primitives: v[1],
                vertex_shader_invocations: v[2],
                clipping_invocations: v[3],
                clipping_primitives: v[4],
                fragment_shader_invocations: v[5],
            })
            .collect())
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        // SAFETY: the owner keeps the pool alive past every submission that writes it.
        unsafe { self.device.handle().destroy_query_pool(self.raw, None) };
    }
}
const _: () = assert!(
    STATISTICS.len() == 6,
    "results::<6> reads one value per statistic"
);
