//! Structured 2-D grid of ignis: cells, nodes and faces, their index maps,
//! struct-of-arrays field storage and boundary-condition descriptions.
