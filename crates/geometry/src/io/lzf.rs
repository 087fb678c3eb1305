//! LZF
