//! The forms of the trace stage a context takes for a scene: row packets or lanes
//! alone, one pixel or four a lane, one kernel or the wavefront, and the switches that
//! set them for measuring ([`super::rules`] says which suit which device).

use super::{GpuContext, trace, wavefront};

impl GpuContext {
    /// This context with the instance lists on or off, whatever the driver.
    pub fn with_instance_lists(mut self, on: bool) -> Self {
        self.instance_lists = on;
        self.pipelines = Default::default();
        self
    }

    /// Whether the trace stage takes the row packets for a scene with `features`.
    pub fn packets_for(&self, features: &crate::frame::Features) -> bool {
        self.packets
            && features.allows_packets()
            && (!features.flat_instances || self.instance_lists)
    }

    /// Which scenes the row packets trace in the wavefront form where they trace one pixel
    /// per lane ([`super::wavefront_suits`]).
    pub fn wavefront(&self) -> wavefront::WaveUse {
        self.wavefront
    }

    /// This context with the wavefront form for every scene that takes the row packets
    /// one pixel per lane, or for none, whatever the driver.
    pub fn with_wavefront(mut self, on: bool) -> Self {
        self.wavefront = if on {
            wavefront::WaveUse::All
        } else {
            wavefront::WaveUse::None
        };
        self.pipelines = Default::default();
        self
    }

    /// How the trace stage runs for a scene with `features`.
    pub fn form_for(&self, features: &crate::frame::Features) -> trace::Form {
        let wavefront = self.wavefront.takes(features);
        trace::Form::of(self.packets_for(features), self.quads_for(features), wavefront)
    }

    /// Whether the row packets trace four pixels per lane for a scene with `features`
    /// (the `main_quads` entry point): one mesh in world space without a ray tree
    /// (`Features::quads`), and the flat scenes that fit them
    /// (`Features::fits_flat_quads`) where this context takes them
    /// ([`Self::with_flat_quads`]).
    pub fn quads_for(&self, features: &crate::frame::Features) -> bool {
        self.packets_for(features)
            && (features.quads || (self.flat_quads && features.fits_flat_quads()))
    }

    /// Whether flat scenes that fit them take the row packets' quads
    /// ([`super::flat_quads_suit`]: only where set, for measuring).
    pub fn flat_quads(&self) -> bool {
        self.flat_quads
    }

    /// This context with the flat scenes' quads on or off (for comparisons).
    pub fn with_flat_quads(mut self, on: bool) -> Self {
        if self.flat_quads != on {
            self.flat_quads = on;
            self.pipelines = Default::default();
        }
        self
    }
}
