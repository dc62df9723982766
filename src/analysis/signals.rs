//! Column tables: CSV in and out.
