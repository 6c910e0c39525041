//! Solid explosive on material points: particles, shape functions and the
//! particle–grid transfers of MODEL.md §6.
