//! What the x86 backends share in shape: the entry points into a target-feature context and
//! the lane operators that are one intrinsic each. The backends differ in their intrinsics
//! and in everything that needs more than one (masks, remainders, lookups, the split), which
//! each writes out in its own file.

/// `run` (enter the target-feature context and call a [`LaneFn`](crate::simd::LaneFn) with
/// the lane type) and `outline` (a [`LaneJob`](crate::lanes::LaneJob) as a function of its own
/// in that context) for lane type `$lane` and target feature `$feature`.
macro_rules! entry_points {
    ($lane:ident, $feature:literal) => {
        #[doc = concat!("Run `f` with the [`", stringify!($lane), "`] lanes, inside a `", $feature, "` context so")]
        /// every lane method inlines to its instruction.
        ///
        /// # Safety
        ///
        #[doc = concat!("The CPU (and the OS, for its registers) must support `", $feature, "`;")]
        #[doc = concat!("`is_x86_feature_detected!(\"", $feature, "\")` checks both.")]
        #[target_feature(enable = $feature)]
        pub(crate) unsafe fn run<F: crate::simd::LaneFn>(f: F) -> F::Output {
            f.call::<$lane>()
        }

        #[doc = concat!("[`Lane::outline`](crate::lanes::Lane::outline) for these lanes: `job` as its own function in the `", $feature, "`")]
        /// context.
        ///
        /// # Safety
        ///
        #[doc = concat!("As [`run`]: the CPU must support `", $feature, "` (it does wherever a lane value exists).")]
        #[target_feature(enable = $feature)]
        #[inline(never)]
        unsafe fn outline<J: crate::lanes::LaneJob<$lane>>(job: J) -> J::Output {
            job.call()
        }
    };
}
pub(crate) use entry_points;

/// `+ - *` on the float lane type `$f` and `^ & |` on the integer lane type `$u`, each one
/// intrinsic on the wrapped registers. (`-x` differs between the backends and is written in
/// each.)
macro_rules! lane_operators {
    (
        $f:ident { add: $add:ident, sub: $sub:ident, mul: $mul:ident },
        $u:ident { xor: $xor:ident, and: $and:ident, or: $or:ident }
    ) => {
        $crate::simd::shape::lane_operators!(@op $f, Add, add, $add);
        $crate::simd::shape::lane_operators!(@op $f, Sub, sub, $sub);
        $crate::simd::shape::lane_operators!(@op $f, Mul, mul, $mul);
        $crate::simd::shape::lane_operators!(@op $u, BitXor, bitxor, $xor);
        $crate::simd::shape::lane_operators!(@op $u, BitAnd, bitand, $and);
        $crate::simd::shape::lane_operators!(@op $u, BitOr, bitor, $or);
    };
    (@op $t:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
        impl core::ops::$trait for $t {
            type Output = $t;
            #[inline(always)]
            fn $method(self, b: $t) -> $t {
                // SAFETY (this and every intrinsic of the backend): the lane types are only
                // created inside `run`, which requires the backend's target feature.
                $t(unsafe { $intrinsic(self.0, b.0) })
            }
        }
    };
}
pub(crate) use lane_operators;

/// Lane methods that are one intrinsic on their arguments' wrapped registers, as a table: each
/// line `fn name(a: Type, ...) -> Wrapper = intrinsic;` (with its doc comment, if any) becomes
/// the `#[inline(always)]` method `Wrapper(intrinsic(a.0, ...))`. Used inside the backends'
/// `impl Lane` blocks; methods with immediates, masks of another type or more than one
/// instruction are written out beside it.
macro_rules! one_intrinsic {
    ($( $(#[$meta:meta])* fn $name:ident($($arg:ident: $ty:ty),*) -> $out:ident = $intrinsic:path; )*) => {
        $(
            $(#[$meta])*
            #[inline(always)]
            fn $name($($arg: $ty),*) -> $out {
                // SAFETY: the lane types are only created inside `run`, which requires the
                // backend's target feature.
                $out(unsafe { $intrinsic($($arg.0),*) })
            }
        )*
    };
}
pub(crate) use one_intrinsic;
