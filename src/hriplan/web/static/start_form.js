// The console's start form: "Adapt to this patient" is ticked for a patient with a
// profile and unticked for one without (the clinician may change it either way).
(function () {
  "use strict";
  const patient = document.getElementById("session-patient");
  const adapt = document.getElementById("session-adapt");
  if (!patient || !adapt) return;
  patient.addEventListener("change", function () {
    const chosen = patient.options[patient.selectedIndex];
    adapt.checked = Number((chosen && chosen.dataset.profile) || 0) > 0;
  });
})();
