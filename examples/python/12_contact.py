"""12: stylus lift-off (contact.hpp): the closed-form velocity at which a 40 um, 2 mm sine lifts the stylus
off (100 mN pressing it through a 10 um preload deflection), and a simulated scan above it."""
import scanbound as sb

probe = sb.probe_from_modal(160, 0.02)
contact = sb.ContactModel(measuring_force_n=0.1, preload_deflection_m=10e-6)
lift, status = sb.liftoff_velocity(probe, contact, 40e-6, 2e-3)
print(f"liftoff_status = {status.name}")
print(f"liftoff_velocity_m_s = {lift:.9e}")
r = sb.simulate_contact(probe, contact, sb.sine_surface(40e-6, 2e-3), sb.uniform_motion(1.5 * lift), length_m=20e-3)
print(f"status = {r.status.name}, flights = {len(r.flights)}")
print(f"longest_flight_s = {max(f.end_s - f.start_s for f in r.flights):.6e}")
print(f"max_gap_m = {max(f.max_gap_m for f in r.flights):.6e}")
