pub mod fe;
pub mod modal_model;
pub mod ritz_plate;
