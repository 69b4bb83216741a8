//! The real-time runtime both nodes share, with no DDS: clocks and the fixed-rate deadline
//! schedule (`timing`), the timing mode (`mode`), the step thread's eventfd and scheduling
//! (`thread`), and the wait-free tap from the step to the PAO monitor (`pao_tap`).
pub mod mode;
pub mod pao_tap;
pub mod thread;
pub mod timing;
